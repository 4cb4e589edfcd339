#include "map__polyline.hpp"

#include <algorithm>
#include <cmath>

namespace coopnav::map::detail
{

double length(const Polyline & pts)
{
  double total = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    total += (pts[i] - pts[i - 1]).norm();
  }
  return total;
}

Polyline dedupe(const Polyline & pts, double eps_m)
{
  Polyline out;
  out.reserve(pts.size());
  for (const auto & p : pts) {
    if (out.empty() || (p - out.back()).norm() > eps_m) {
      out.push_back(p);
    }
  }
  // Keep the exact last point: it is a crossroad centre other lanes meet at.
  if (!pts.empty() && out.size() >= 2 && (pts.back() - out.back()).norm() > 0.0) {
    out.back() = pts.back();
  }
  return out;
}

Polyline trim(const Polyline & pts, double s0_m, double s1_m)
{
  Polyline out;
  if (pts.size() < 2) {
    return pts;
  }
  const double total = length(pts);
  s0_m = std::clamp(s0_m, 0.0, total);
  s1_m = std::clamp(s1_m, s0_m, total);
  double s = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const double seg = (pts[i] - pts[i - 1]).norm();
    const double a = s;
    const double b = s + seg;
    auto at = [&](double t_s) {
      return seg > 0.0 ? Polyline::value_type(pts[i - 1] + (pts[i] - pts[i - 1]) * ((t_s - a) / seg))
                       : pts[i - 1];
    };
    if (out.empty() && s0_m <= b) {
      out.push_back(at(s0_m));
    }
    if (!out.empty()) {
      if (s1_m <= b) {
        out.push_back(at(s1_m));
        break;
      }
      out.push_back(pts[i]);
    }
    s = b;
  }
  return dedupe(out);
}

Polyline offset_left(const Polyline & pts, double d_m)
{
  if (pts.size() < 2 || d_m == 0.0) {
    return pts;
  }
  auto left_normal = [&](std::size_t i) {  // of piece i -> i+1
    const core::Vec2 t = (pts[i + 1] - pts[i]).normalized();
    return core::Vec2(-t.y(), t.x());
  };
  Polyline out(pts.size());
  out.front() = pts.front() + d_m * left_normal(0);
  out.back() = pts.back() + d_m * left_normal(pts.size() - 2);
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
    const core::Vec2 n1 = left_normal(i - 1);
    const core::Vec2 n2 = left_normal(i);
    core::Vec2 m = n1 + n2;
    if (m.norm() < 1e-9) {  // hairpin: no bisector, fall back to the incoming normal
      out[i] = pts[i] + d_m * n1;
      continue;
    }
    m.normalize();
    const double scale = std::min(1.0 / std::max(m.dot(n1), 1e-9), 3.0);
    out[i] = pts[i] + d_m * scale * m;
  }
  return out;
}

}  // namespace coopnav::map::detail
