// Conflict regions between two itineraries (thesis §5.3.2).
#include <algorithm>
#include <cmath>
#include <limits>

#include "coopnav/conflict/conflict.hpp"

namespace coopnav::conflict
{
namespace
{

constexpr double kInf = std::numeric_limits<double>::infinity();
using Lane = map::Itinerary::LaneStretch;
using Pass = map::Itinerary::CrossroadPass;

bool same_lane(const Lane & x, const Lane & y)
{
  return x.tg_edge != map::kInvalidId && x.tg_edge == y.tg_edge;
}

bool opposite_lanes(const Lane & x, const Lane & y)
{
  return x.street != map::kInvalidId && x.street == y.street && x.forward != y.forward;
}

struct Hit
{
  double t_a;  // parameter along a's connector
  double t_b;
  bool collinear;
};

// Intersection of segments p0p1 and q0q1; collinear overlaps are reported as collinear.
bool intersect(const core::Vec2 & p0, const core::Vec2 & p1, const core::Vec2 & q0,
               const core::Vec2 & q1, Hit & hit)
{
  const core::Vec2 r = p1 - p0;
  const core::Vec2 s = q1 - q0;
  const double denom = r.x() * s.y() - r.y() * s.x();
  const core::Vec2 qp = q0 - p0;
  constexpr double kEps = 1e-9;
  if (std::abs(denom) < kEps * std::max(1.0, r.norm() * s.norm())) {
    const double cross = qp.x() * r.y() - qp.y() * r.x();
    if (std::abs(cross) > kEps * std::max(1.0, r.norm()) || r.squaredNorm() == 0.0) {
      return false;  // parallel, apart
    }
    const double t0 = qp.dot(r) / r.squaredNorm();
    const double t1 = (q1 - p0).dot(r) / r.squaredNorm();
    if (std::max(t0, t1) < 0.0 || std::min(t0, t1) > 1.0) {
      return false;
    }
    hit = {std::clamp(0.5 * (std::max(0.0, std::min(t0, t1)) + std::min(1.0, std::max(t0, t1))),
                      0.0, 1.0),
           0.5, true};
    return true;
  }
  const double t = (qp.x() * s.y() - qp.y() * s.x()) / denom;
  const double u = (qp.x() * r.y() - qp.y() * r.x()) / denom;
  if (t < -kEps || t > 1.0 + kEps || u < -kEps || u > 1.0 + kEps) {
    return false;
  }
  hit = {std::clamp(t, 0.0, 1.0), std::clamp(u, 0.0, 1.0), false};
  return true;
}

ConflictRegion make_region(ConflictKind kind, double a1, double a2, double b1, double b2,
                           double len_a, double len_b)
{
  ConflictRegion r;
  r.kind = kind;
  r.mfd_ab_m = a2 - a1;
  r.mfd_ba_m = b2 - b1;
  r.a_x1_m = std::clamp(a1, 0.0, len_a);
  r.a_x2_m = std::clamp(a2, 0.0, len_a);
  r.b_x1_m = std::clamp(b1, 0.0, len_b);
  r.b_x2_m = std::clamp(b2, 0.0, len_b);
  return r;
}

double direction_angle(const core::Vec2 & u, const core::Vec2 & v)
{
  const double nu = u.norm();
  const double nv = v.norm();
  if (nu == 0.0 || nv == 0.0) {
    return 0.0;
  }
  return std::acos(std::clamp(u.dot(v) / (nu * nv), -1.0, 1.0));
}

}  // namespace

double fold_crossing_angle(double angle_rad)
{
  const double a = std::abs(core::wrap_angle(angle_rad));  // [0, pi]
  return a > 0.5 * core::kPi ? core::kPi - a : a;
}

double max_forbidden_distance(double alpha_rad, double vehicle_length_m)
{
  const double a = fold_crossing_angle(alpha_rad);
  if (a <= 0.0) {
    return kInf;
  }
  return 2.0 * vehicle_length_m * (std::cos(a) / std::sin(a)) + 2.0 * vehicle_length_m / std::sin(a);
}

double forbidden_time_interval(double mfd_ji_m, double v_j_mps)
{
  return v_j_mps > 0.0 ? mfd_ji_m / v_j_mps : kInf;
}

std::vector<ConflictRegion> find_conflicts(const map::Itinerary & a, const map::Itinerary & b,
                                           double vehicle_length_m)
{
  ConflictParams params;
  params.vehicle_length_m = vehicle_length_m;
  return find_conflicts(a, b, params);
}

std::vector<ConflictRegion> find_conflicts(const map::Itinerary & a, const map::Itinerary & b,
                                           const ConflictParams & params)
{
  const double L = params.vehicle_length_m;
  const double len_a = a.length_m();
  const double len_b = b.length_m();
  const auto & la = a.lanes();
  const auto & lb = b.lanes();
  std::vector<ConflictRegion> out;

  // Street stretches: maximal runs only (a run starts where the previous pair does not match).
  for (std::size_t i = 0; i < la.size(); ++i) {
    for (std::size_t j = 0; j < lb.size(); ++j) {
      if (same_lane(la[i], lb[j]) && !(i > 0 && j > 0 && same_lane(la[i - 1], lb[j - 1]))) {
        std::size_t k = 1;
        while (i + k < la.size() && j + k < lb.size() && same_lane(la[i + k], lb[j + k])) {
          ++k;
        }
        ConflictRegion r =
          make_region(ConflictKind::SameDirection, la[i].begin_s_m, la[i + k - 1].end_s_m,
                      lb[j].begin_s_m, lb[j + k - 1].end_s_m, len_a, len_b);
        r.a_edge = la[i].tg_edge;
        r.b_edge = lb[j].tg_edge;
        out.push_back(r);
      }
      if (opposite_lanes(la[i], lb[j]) &&
          !(i > 0 && j + 1 < lb.size() && opposite_lanes(la[i - 1], lb[j + 1]))) {
        std::size_t k = 1;
        while (i + k < la.size() && j >= k && opposite_lanes(la[i + k], lb[j - k])) {
          ++k;
        }
        ConflictRegion r =
          make_region(ConflictKind::Opposite, la[i].begin_s_m, la[i + k - 1].end_s_m,
                      lb[j - k + 1].begin_s_m, lb[j].end_s_m, len_a, len_b);
        r.a_edge = la[i].tg_edge;
        r.b_edge = lb[j].tg_edge;
        out.push_back(r);
      }
    }
  }

  // Crossroads passed by both.
  for (const Pass & pa : a.crossroads()) {
    for (const Pass & pb : b.crossroads()) {
      if (pa.node != pb.node) {
        continue;
      }
      const bool same_in = pa.in_edge != map::kInvalidId && pa.in_edge == pb.in_edge;
      const bool same_out = pa.out_edge != map::kInvalidId && pa.out_edge == pb.out_edge;
      if (same_in && same_out) {
        continue;  // part of a same-direction run
      }
      const core::Vec2 a0 = a.position(pa.entry_s_m);
      const core::Vec2 a1 = a.position(pa.exit_s_m);
      const core::Vec2 b0 = b.position(pb.entry_s_m);
      const core::Vec2 b1 = b.position(pb.exit_s_m);
      const double theta = direction_angle(a1 - a0, b1 - b0);
      ConflictRegion r;
      if (same_out) {  // merge into one lane: the turn and one vehicle length after it
        r = make_region(ConflictKind::Merge, pa.entry_s_m, pa.exit_s_m + L, pb.entry_s_m,
                        pb.exit_s_m + L, len_a, len_b);
        r.alpha_rad = fold_crossing_angle(theta);
      } else if (same_in) {  // split from one lane: one vehicle length before and the turn
        r = make_region(ConflictKind::Merge, pa.entry_s_m - L, pa.exit_s_m, pb.entry_s_m - L,
                        pb.exit_s_m, len_a, len_b);
        r.alpha_rad = fold_crossing_angle(theta);
      } else {
        Hit hit{};
        if (!intersect(a0, a1, b0, b1, hit)) {
          continue;
        }
        const double alpha = hit.collinear ? 0.0 : fold_crossing_angle(theta);
        if (alpha >= params.min_crossing_angle_rad) {
          const double mfd = max_forbidden_distance(alpha, L);
          const double sa = pa.entry_s_m + hit.t_a * (pa.exit_s_m - pa.entry_s_m);
          const double sb = pb.entry_s_m + hit.t_b * (pb.exit_s_m - pb.entry_s_m);
          r = make_region(ConflictKind::Crossing, sa - 0.5 * mfd, sa + 0.5 * mfd, sb - 0.5 * mfd,
                          sb + 0.5 * mfd, len_a, len_b);
          r.mfd_ab_m = mfd;
          r.mfd_ba_m = mfd;  // same L for both vehicles: eq. 5.28 = eq. 5.29
        } else {
          // Small angle: the formula diverges; bound the region by the turn plus L each side.
          const ConflictKind kind =
            theta < 0.5 * core::kPi ? ConflictKind::Merge : ConflictKind::Opposite;
          r = make_region(kind, pa.entry_s_m - L, pa.exit_s_m + L, pb.entry_s_m - L,
                          pb.exit_s_m + L, len_a, len_b);
        }
        r.alpha_rad = alpha;
      }
      r.crossroad = pa.node;
      out.push_back(r);
    }
  }

  std::stable_sort(out.begin(), out.end(), [](const ConflictRegion & x, const ConflictRegion & y) {
    return x.a_x1_m < y.a_x1_m;
  });
  return out;
}

}  // namespace coopnav::conflict
