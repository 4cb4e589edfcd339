// The line a car drives along an itinerary's polygon (see driven_line.hpp). Moved here from
// tiji's corridor builder so that the stop lines are computed on the same line.
#include "coopnav/map/driven_line.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "coopnav/core/angles.hpp"

namespace coopnav::map
{
namespace
{

using Points = std::vector<core::Vec2>;

double heading(const core::Vec2 & from, const core::Vec2 & to)
{
  return std::atan2(to.y() - from.y(), to.x() - from.x());
}

// Signed turn at vertex v of p (left > 0).
double turn_at(const Points & p, std::size_t v)
{
  return core::angle_diff(heading(p[v], p[v + 1]), heading(p[v - 1], p[v]));
}

double distance_to_segment(const core::Vec2 & q, const core::Vec2 & a, const core::Vec2 & b)
{
  const core::Vec2 ab = b - a;
  const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (a + t * ab - q).norm();
}

// The centreline polygon on its way to a corridor: its vertices, their arc length on the
// itinerary (a merged corner: the middle of the piece it replaced) and whether a vertex must
// stay where it is (the ends, the street anchors).
struct Polygon
{
  Points p;
  std::vector<double> s;
  std::vector<bool> fixed;

  void push(const core::Vec2 & q, double s_q, bool fix)
  {
    p.push_back(q);
    s.push_back(s_q);
    fixed.push_back(fix);
  }
  void erase(std::size_t i)
  {
    p.erase(p.begin() + static_cast<std::ptrdiff_t>(i));
    s.erase(s.begin() + static_cast<std::ptrdiff_t>(i));
    fixed.erase(fixed.begin() + static_cast<std::ptrdiff_t>(i));
  }
};

void douglas_peucker(const Points & p, std::size_t lo, std::size_t hi, double tol,
                     std::vector<bool> & keep)
{
  double worst = 0.0;
  std::size_t at = lo;
  for (std::size_t i = lo + 1; i < hi; ++i) {
    const double d = distance_to_segment(p[i], p[lo], p[hi]);
    if (d > worst) {
      worst = d;
      at = i;
    }
  }
  if (worst > tol) {
    keep[at] = true;
    douglas_peucker(p, lo, at, tol, keep);
    douglas_peucker(p, at, hi, tol, keep);
  }
}

Polygon simplify(const Polygon & poly, double tol)
{
  std::vector<bool> keep(poly.p.size(), false);
  keep.front() = keep.back() = true;
  douglas_peucker(poly.p, 0, poly.p.size() - 1, tol, keep);
  Polygon out;
  for (std::size_t i = 0; i < poly.p.size(); ++i) {
    if (keep[i]) {
      out.push(poly.p[i], poly.s[i], poly.fixed[i]);
    }
  }
  return out;
}

// Replaces the shortest piece below min_len by one corner, until none is left. An end piece
// loses its inner vertex (the itinerary's ends stay where they are), as does a piece with one
// fixed end; a piece between two fixed vertices stays.
Polygon merge_short_pieces(Polygon poly, double min_len)
{
  const Points & p = poly.p;
  const std::vector<bool> & fixed = poly.fixed;
  while (p.size() > 2) {
    std::size_t best = p.size();
    double best_len = min_len;
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {  // piece i -> i + 1
      const double len = (p[i + 1] - p[i]).norm();
      if (len < best_len && !(fixed[i] && fixed[i + 1])) {
        best_len = len;
        best = i;
      }
    }
    if (best == p.size()) {
      break;
    }
    const std::size_t i = best;
    if (fixed[i] || fixed[i + 1]) {
      poly.erase(fixed[i] ? i + 1 : i);
      continue;
    }
    const double t0 = turn_at(p, i);
    const double t1 = turn_at(p, i + 1);
    const core::Vec2 middle = 0.5 * (p[i] + p[i + 1]);
    core::Vec2 corner = middle;
    if (t0 * t1 > 0.0 && std::abs(t0 + t1) > 0.05 && std::abs(t0 + t1) < 0.9 * core::kPi) {
      // Where the pieces before and after meet: both corners turn the same way.
      const core::Vec2 d0 = (p[i] - p[i - 1]).normalized();
      const core::Vec2 d1 = (p[i + 2] - p[i + 1]).normalized();
      const double cross = d0.x() * d1.y() - d0.y() * d1.x();
      const core::Vec2 w = p[i + 1] - p[i];
      const core::Vec2 meet = p[i] + (w.x() * d1.y() - w.y() * d1.x()) / cross * d0;
      // Nearly parallel neighbours meet far away: that would be a spike, not a corner.
      if ((meet - middle).norm() <= 2.0 * best_len + 1.0) {
        corner = meet;
      }
    }
    poly.p[i] = corner;
    poly.s[i] = 0.5 * (poly.s[i] + poly.s[i + 1]);
    poly.erase(i + 1);
  }
  return poly;
}

// Fillets every corner of p, sampled every step_m; the arc at vertex v passes at most
// max_offset[v] inside it, but not tighter than o.min_corner_radius_m (room permitting).
Points fillet(const Points & p, const std::vector<double> & max_offset, const RoundingOptions & o)
{
  Points out{p.front()};
  auto emit = [&out](const core::Vec2 & q) {
    if ((q - out.back()).norm() >= 1e-3) {
      out.push_back(q);
    }
  };
  auto straight_to = [&](const core::Vec2 & to) {
    const core::Vec2 from = out.back();
    const int k = std::max(1, static_cast<int>(std::ceil((to - from).norm() / o.step_m)));
    for (int j = 1; j <= k; ++j) {
      emit(from + (to - from) * (static_cast<double>(j) / k));
    }
  };
  auto rotate = [](const core::Vec2 & r, double a) -> core::Vec2 {
    return core::Vec2{std::cos(a) * r.x() - std::sin(a) * r.y(),
                      std::sin(a) * r.x() + std::cos(a) * r.y()};
  };
  // Arc from `from` around `centre` by the signed angle `angle`; returns its end.
  auto arc = [&](const core::Vec2 & centre, const core::Vec2 & from, double angle) -> core::Vec2 {
    const double radius = (from - centre).norm();
    const int k = std::max(2, static_cast<int>(std::ceil(radius * std::abs(angle) / o.step_m)));
    for (int j = 1; j <= k; ++j) {
      emit(centre + rotate(from - centre, angle * j / k));
    }
    return centre + rotate(from - centre, angle);
  };
  for (std::size_t v = 1; v + 1 < p.size(); ++v) {
    const double turn = turn_at(p, v);
    const double half = 0.5 * std::abs(turn);
    const double room = std::min(0.5 * (p[v] - p[v - 1]).norm(), 0.5 * (p[v + 1] - p[v]).norm());
    const double r_u = o.u_turn_radius_m;
    if (r_u > 0.0 && std::abs(turn) > 2.0 * core::kPi / 3.0 && room / std::tan(half) < r_u) {
      // Light bulb: turn away by beta, around by |turn| + 2 beta, away again by beta; three
      // arcs of radius r_u tangent to each other and to both pieces, symmetric about the axis
      // through the corner perpendicular to the corner's bisector. The middle arc's centre c2
      // lies on that axis: at the corner (beta = 60 degrees, sqrt(3) r_u of each piece used)
      // or, where the pieces are shorter than that, moved along the axis past the corner
      // until the loop starts within half of each piece.
      const double sigma = turn > 0.0 ? 1.0 : -1.0;
      const core::Vec2 x = (p[v] - p[v - 1]).normalized();
      const core::Vec2 y = sigma * core::Vec2{-x.y(), x.x()};  // towards the turn
      const core::Vec2 axis = -std::sin(half) * x + std::cos(half) * y;
      // Along the incoming piece, where the first arc starts for c2 = corner + k * axis
      // (local frame: corner at the origin, x along the piece, y towards the turn).
      auto start_of = [&](double k) {
        const double cx = -k * std::sin(half);
        const double cy = k * std::cos(half);
        const double dy = r_u + cy;
        return cx - std::sqrt(std::max(0.0, 4.0 * r_u * r_u - dy * dy));
      };
      double k = 0.0;
      if (-start_of(0.0) > room) {
        double lo = -(2.0 * r_u + room);  // past the corner: k < 0
        double hi = 0.0;
        for (int it = 0; it < 40; ++it) {
          const double mid = 0.5 * (lo + hi);
          (-start_of(mid) > room ? hi : lo) = mid;
        }
        k = lo;
      }
      const core::Vec2 c2 = p[v] + k * axis;
      const core::Vec2 a = p[v] + start_of(k) * x;
      const core::Vec2 c1 = a - r_u * y;
      const core::Vec2 to_c2 = c2 - c1;
      const double beta = std::atan2(to_c2.dot(x), to_c2.dot(y));
      straight_to(a);
      const core::Vec2 p1 = arc(c1, a, -sigma * beta);
      const core::Vec2 p2 = arc(c2, p1, sigma * (std::abs(turn) + 2.0 * beta));
      arc(2.0 * p2 - c2, p2, -sigma * beta);
      continue;
    }
    if (half < 1e-4 || half > 0.5 * core::kPi - 1e-3) {  // straight on, or a full U-turn
      straight_to(p[v]);
      continue;
    }
    const core::Vec2 d_in = (p[v] - p[v - 1]).normalized();
    const double offset_per_radius = 1.0 / std::cos(half) - 1.0;  // corner point to arc
    const double offset_radius = std::max(max_offset[v] / offset_per_radius, o.min_corner_radius_m);
    const double tangent =
      std::min({room, std::min(o.max_fillet_radius_m, offset_radius) * std::tan(half)});
    const double radius = tangent / std::tan(half);
    const core::Vec2 a = p[v] - tangent * d_in;
    straight_to(a);
    const core::Vec2 centre = a + (turn > 0.0 ? 1.0 : -1.0) * radius * core::Vec2{-d_in.y(), d_in.x()};
    const core::Vec2 r0 = a - centre;
    const int k = std::max(2, static_cast<int>(std::ceil(radius * std::abs(turn) / o.step_m)));
    for (int j = 1; j <= k; ++j) {
      const double c = std::cos(turn * j / k);
      const double s = std::sin(turn * j / k);
      emit(centre + core::Vec2{c * r0.x() - s * r0.y(), s * r0.x() + c * r0.y()});
    }
  }
  straight_to(p.back());
  return out;
}

// The polygon's point at arc length s (s within its range; linear between vertices).
core::Vec2 position_on(const Polygon & poly, double s)
{
  const auto it = std::upper_bound(poly.s.begin(), poly.s.end(), s);
  if (it == poly.s.begin()) {
    return poly.p.front();
  }
  if (it == poly.s.end()) {
    return poly.p.back();
  }
  const std::size_t i = static_cast<std::size_t>(it - poly.s.begin());
  const double len = poly.s[i] - poly.s[i - 1];
  const double t = len > 1e-12 ? (s - poly.s[i - 1]) / len : 0.0;
  return poly.p[i - 1] + t * (poly.p[i] - poly.p[i - 1]);
}

// The corner offset bound at each vertex: the street bound away from crossroads.
std::vector<double> corner_offsets(const Polygon & poly, const std::vector<PassSpan> & passes,
                                   const RoundingOptions & o)
{
  std::vector<double> out;
  out.reserve(poly.s.size());
  for (const double s : poly.s) {
    const bool street = crossroad_weight(passes, s, o.crossroad_apron_m) == 0.0;
    out.push_back(street ? std::min(o.max_corner_offset_m, o.street_corner_offset_m)
                         : o.max_corner_offset_m);
  }
  return out;
}

// Fixed vertices on the lane centre where each crossroad's aprons and their tapers end (where
// they lie on a street, outside every other crossroad's): a corner merged from a cluster of short pieces
// inside a junction moves off the lane, and the straight from it to the next distant vertex
// would stay off the lane for tens of metres of street (1.6 m measured 20 m past a Krems
// junction). Anchored, the corridor is back on the lane centre where the street begins.
// Anchor positions are taken on `raw`, the polygon before simplification (the itinerary's).
Polygon with_street_anchors(const Polygon & poly, const Polygon & raw,
                            const std::vector<PassSpan> & passes, const RoundingOptions & o)
{
  std::vector<double> anchors;
  for (const PassSpan & pass : passes) {
    const double reach = 2.0 * o.crossroad_apron_m;  // the apron and its taper
    for (const double a : {pass.entry_s_m - reach, pass.exit_s_m + reach}) {
      const bool street = std::none_of(passes.begin(), passes.end(), [&](const PassSpan & q) {
        return a > q.entry_s_m - reach + 1e-6 && a < q.exit_s_m + reach - 1e-6;
      });
      if (street && a > poly.s.front() + 1e-3 && a < poly.s.back() - 1e-3) {
        anchors.push_back(a);
      }
    }
  }
  std::sort(anchors.begin(), anchors.end());
  Polygon out;
  std::size_t next = 0;
  for (std::size_t i = 0; i < poly.p.size(); ++i) {
    for (; next < anchors.size() && anchors[next] < poly.s[i]; ++next) {
      const core::Vec2 at = position_on(raw, anchors[next]);
      if ((at - poly.p[i]).norm() >= 1e-3) {
        out.push(at, anchors[next], true);
      }
    }
    out.push(poly.p[i], poly.s[i], poly.fixed[i]);
  }
  return out;
}

}  // namespace

double crossroad_weight(const std::vector<PassSpan> & passes, double s, double apron_m)
{
  double weight = 0.0;
  for (const PassSpan & pass : passes) {
    const double outside =
      std::max({0.0, pass.entry_s_m - apron_m - s, s - pass.exit_s_m - apron_m});
    weight = std::max(weight, std::clamp(1.0 - outside / std::max(apron_m, 1e-6), 0.0, 1.0));
  }
  return weight;
}

std::vector<PolygonProjection> project_forward(const std::vector<core::Vec2> & line,
                                               const std::vector<core::Vec2> & points,
                                               const std::vector<double> & s, double s_from_m)
{
  std::size_t seg = 0;
  while (seg + 2 < s.size() && s[seg + 1] <= s_from_m) {
    ++seg;
  }
  std::vector<PolygonProjection> out;
  out.reserve(line.size());
  for (const core::Vec2 & q : line) {
    PolygonProjection best{s.empty() ? 0.0 : s[seg], std::numeric_limits<double>::infinity()};
    std::size_t best_seg = seg;
    double walked = 0.0;  // beyond the previous match's segment, however long that one is
    for (std::size_t j = seg; j + 1 < points.size() && walked < 40.0; ++j) {
      const core::Vec2 ab = points[j + 1] - points[j];
      const double t = std::clamp((q - points[j]).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
      const double d = (points[j] + t * ab - q).norm();
      if (d < best.off_m) {
        best = {s[j] + t * (s[j + 1] - s[j]), d};
        best_seg = j;
      }
      walked += j > seg ? ab.norm() : 0.0;
    }
    seg = best_seg;
    out.push_back(best);
  }
  return out;
}

std::vector<core::Vec2> driven_line(const std::vector<core::Vec2> & points,
                                    const std::vector<double> & s,
                                    const std::vector<PassSpan> & passes,
                                    const RoundingOptions & options)
{
  Polygon raw;
  for (std::size_t i = 0; i < points.size(); ++i) {
    raw.push(points[i], s[i], i == 0 || i + 1 == points.size());
  }
  if (raw.p.size() < 2) {
    return raw.p;
  }
  const Polygon polygon = merge_short_pieces(
    with_street_anchors(simplify(raw, options.simplify_tolerance_m), raw, passes, options),
    options.min_piece_m);
  return fillet(polygon.p, corner_offsets(polygon, passes, options), options);
}

}  // namespace coopnav::map
