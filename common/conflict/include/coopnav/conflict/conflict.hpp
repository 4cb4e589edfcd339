#ifndef COOPNAV__CONFLICT__CONFLICT_HPP_
#define COOPNAV__CONFLICT__CONFLICT_HPP_

#include <cstdint>
#include <vector>

#include "coopnav/core/angles.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/map/topological_graph.hpp"

namespace coopnav::conflict
{

/// What kind of sharing a conflict region stands for (thesis §5.3.1).
enum class ConflictKind : std::uint8_t
{
  Crossing = 0,       ///< paths cross inside a crossroad (external surveillance)
  Opposite = 1,       ///< opposite directions: a two-way street, or a near head-on turn
  SameDirection = 2,  ///< same lanes one after the other (pilot surveillance, platooning)
  Merge = 3,          ///< paths join or split at a small angle at a crossroad (bounded region)
};

/// One conflict region C = [x1, x2] on each of the two itineraries (thesis §5.3.2).
struct ConflictRegion
{
  ConflictKind kind{ConflictKind::Crossing};
  /// Crossroad (TG node) for Crossing and Merge; kInvalidId for street stretches.
  std::uint32_t crossroad{map::kInvalidId};
  /// First TG edge of the shared stretch on a / on b (Opposite, SameDirection), else kInvalidId.
  std::uint32_t a_edge{map::kInvalidId};
  std::uint32_t b_edge{map::kInvalidId};
  double a_x1_m{0.0};  ///< region on itinerary a [m of arc length]
  double a_x2_m{0.0};
  double b_x1_m{0.0};  ///< region on itinerary b
  double b_x2_m{0.0};
  /// Crossing angle folded into [0, pi/2] (180 deg - alpha above 90 deg); 0 for street stretches.
  double alpha_rad{0.0};
  /// MFD(a, b): length of a's region crossing b (eq. 5.28); for non-crossings, a_x2 - a_x1
  /// before clamping to the itinerary.
  double mfd_ab_m{0.0};
  double mfd_ba_m{0.0};  ///< MFD(b, a), along b
};

/// Tunables of the conflict geometry.
struct ConflictParams
{
  double vehicle_length_m{4.5};  ///< standard vehicle length L [m]
  /// Below this folded angle the MFD formula is not used (it diverges as alpha -> 0): the
  /// conflict is a merge / split (or near head-on) with a region bounded by the crossroad's
  /// connectors plus L on each side. At 20 deg the formula already gives ~11 L.
  double min_crossing_angle_rad{core::deg_to_rad(20.0)};
};

/// Folds an angle between two directions, in [0, pi], into [0, pi/2] (thesis: use 180 - alpha
/// above 90 degrees).
double fold_crossing_angle(double angle_rad);

/// Maximum Forbidden Distance, eq. 5.28: 2 L cot(alpha) + 2 L csc(alpha), alpha folded first.
/// 90 deg gives 2 L. \pre alpha > 0 after folding (else +infinity).
double max_forbidden_distance(double alpha_rad, double vehicle_length_m);

/// Forbidden Time Interval FTI(Ai, Aj) = MFD(Aj, Ai) / V_j (eq. 5.30) [s]; +inf if v_j <= 0.
double forbidden_time_interval(double mfd_ji_m, double v_j_mps);

/// All conflict regions between itineraries a and b (thesis §5.3.2):
/// - SameDirection for each maximal run of shared consecutive lanes (same TG edges);
/// - Opposite for each maximal run of the same street driven in opposite directions;
/// - at each crossroad both pass: nothing if they use the same in- and out-lane (covered by
///   the run); Merge if they share only the out-lane ([entry, exit + L]) or only the in-lane
///   ([entry - L, exit]); otherwise the straight connectors are intersected: at a folded
///   angle >= min_crossing_angle a Crossing centred on the crossing point with length MFD on
///   each, below it a Merge (< 90 deg unfolded) or Opposite (near head-on) region
///   [entry - L, exit + L]. Connectors that do not meet give no region (e.g. two right turns).
/// Regions are clamped to [0, length] and sorted by a_x1_m. O(|a| |b|) in lanes and passes.
std::vector<ConflictRegion> find_conflicts(const map::Itinerary & a, const map::Itinerary & b,
                                           const ConflictParams & params);
std::vector<ConflictRegion> find_conflicts(const map::Itinerary & a, const map::Itinerary & b,
                                           double vehicle_length_m);

/// Non-return point, eq. 5.33: nrp = x1 - v^2 / (2 a_max) [m]: the last arc length from which
/// a vehicle at speed v can still stop before the region entry x1. \pre a_max > 0.
double non_return_point(double x1_m, double v_mps, double a_max_mps2);

/// Time interval [enter, exit] during which a vehicle is inside a region [s].
/// enter >= exit means "never" (+inf, +inf is used for that).
struct TimeWindow
{
  double enter_s{0.0};
  double exit_s{0.0};
  bool empty() const { return !(enter_s < exit_s); }
};

/// Window at constant speed v from arc length s at time now_s, for region [x1, x2].
/// Inside and stopped: [now, +inf). Before and stopped, or already past x2: empty.
TimeWindow occupancy_window(double s_m, double v_mps, double x1_m, double x2_m, double now_s = 0.0);

/// Widest window for a speed that may vary in [v_min, v_max]: enter at v_max, leave at v_min
/// (v_min <= 0: never leaves). Past x2: empty.
TimeWindow arrival_window(double s_m, double v_min_mps, double v_max_mps, double x1_m,
                          double x2_m, double now_s = 0.0);

/// Length of the common part of two windows [s] (0 if disjoint or either is empty).
double window_overlap_s(const TimeWindow & a, const TimeWindow & b);

/// True if the windows, each widened by `margin_s` on both sides, share a moment.
bool windows_overlap(const TimeWindow & a, const TimeWindow & b, double margin_s = 0.0);

}  // namespace coopnav::conflict

#endif  // COOPNAV__CONFLICT__CONFLICT_HPP_
