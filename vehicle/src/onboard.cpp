#include "coopnav/vehicle/onboard.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include <time.h>

#include "coopnav/core/angles.hpp"
#include "coopnav/kinematics/braking.hpp"
#include "coopnav/platoon/l_psi.hpp"
#include "coopnav/priority/travel_time.hpp"
#include "coopnav/tiji/itinerary_corridor.hpp"
#include "coopnav/tiji/lane_exits.hpp"

namespace coopnav::vehicle
{
namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
// A car whose projection onto our itinerary is within this of it, heading within this
// angle of ours, is in our lane; crossing and oncoming traffic is the crossroad's business.
constexpr double kSameLaneLateralM = 2.0;
constexpr double kSameLaneHeadingRad = 0.9;
// A dodging car whose centre is this close to our path reaches over our lane: two 1.8 m wide
// bodies and 0.5 m between them [m].
constexpr double kDodgerLateralM = 2.3;
// Vehicles are forgotten only after their END, or after this long without a state (a car
// that fell silent stays an obstacle where it was last seen until then).
constexpr double kForgetAfterS = 30.0;
// A car last heard standing that an owner still hears is alive: we are the ones not hearing
// it (a reader or participant of ours made anew and not matched yet). It stays where it
// stood, up to this long after its last state: past the longest wait between two repairs of
// our hearing (kLongestRepairWaitS, 160 s, vehicle/src/main.cpp), plus a discovery. A Cyclone
// car that rejoined did not hear the car standing ahead of it for 88 s, forgot it at 30 s and
// crept into it (Krems N = 100, session 35).
constexpr double kForgetHeardStandingAfterS = 200.0;
// A vehicle not heard from for this long is no longer assumed to be in a crossroad box. As
// long as it is remembered at all: a car that died in the box is still there (it was 5 s,
// and a car crossed the box through the wreck of a killed one 9 s after it fell silent).
constexpr double kBoxMemoryS = kForgetAfterS;
// A car ahead not heard from for this long has fallen silent (states come at 10 Hz; at 20 %
// loss ten in a row are lost once in 10^7): where it is, is no longer known [s].
constexpr double kSilentLeaderS = 1.0;
// Two slots at one crossroad closer than this in time mean the vehicles were coordinated.
constexpr double kConflictWindowS = 10.0;
// A slot table giving us a slot that opened more than this long ago, or opens more than
// kFarthestSlotS ahead, is not from a sane owner (an owner plans seconds ahead) [s].
constexpr double kOldestSlotS = 60.0;
constexpr double kFarthestSlotS = 3600.0;
// Resolution of the itinerary -> corridor tables [m].
constexpr double kTableStepM = 0.5;
// The corridor goes on straight this far beyond the itinerary's end, so that the MDL goal
// never sits on the end of the corridor, where Tiji would stop the car: a trip ends when the
// front crosses the end of its last lane, at speed (as the free-flow reference assumes).
constexpr double kCorridorExtensionM = 60.0;
// Windows of the progress searches per step, behind and ahead of the previous value [m]:
// ahead covers a step at top speed plus the jump of a projection across a corner.
constexpr double kProgressBackM = 2.0;
constexpr double kProgressAheadM = 8.0;
// Further from the corridor centreline than this, the car is off its lane: it searches its
// progress this far ahead, and its MDL goal is at least kRejoinHorizonM ahead [m].
constexpr double kOffLaneM = 1.5;
constexpr double kRejoinAheadM = 25.0;
constexpr double kRejoinHorizonM = 16.0;
// CDL: fixed-t_g plans for a slot whose entry is at most this far ahead [m] and at least
// this much later than the earliest arrival [s]; otherwise the free plan and the slot-timing
// speed law do the job.
constexpr double kCdlRangeM = 80.0;
constexpr double kCdlEarlyS = 0.5;
// The slot-timing law paces a car to reach the region this long after its slot opens [s].
constexpr double kSlotPaceMarginS = 0.1;
// A committed car drives at the laws' pace from this far before the region entry on [m].
constexpr double kMaxEffortBeforeEntryM = 50.0;
// A stop line closer than the braking distance plus this, once committed to the region before
// it, is decided with that region [m].
constexpr double kDecidedApartM = 1.0;
// Below kCreepMps, a failed plan's acceleration is raised to at least kCreepAccelMps2 (the
// laws' permitting), so that the best trajectory of a failed plan never holds a car still.
constexpr double kCreepMps = 1.0;
// How long an agent and an uncontrolled car both stand before the agent stops giving way to
// it at a crossroad (Onboard::others_inside_or_coming) [s]: longer than any start-up of a car
// held by another car, well short of the minutes of a standoff. The uncontrolled car gives way
// from kStandoffYieldS on, and to the agent that sets off for kStandoffSetOffS after, so both
// agree who goes well before either moves.
constexpr double kStandoffS = 5.0;
constexpr double kStandoffYieldS = kStandoffS - 1.0;
constexpr double kStandoffSetOffS = 3.0;
// Below this a car stands still for the standoff rule [m/s] (the crossroad rule's "can no
// longer stop" exception starts above it).
constexpr double kStandingStillMps = 0.5;
// News older than this is not trusted to say a car still stands [s] (states come at 10 Hz).
constexpr double kStandingNewsS = 1.0;
constexpr double kCreepAccelMps2 = 0.5;
// Below this the car counts as standing (and a standing car the laws hold needs no plan).
constexpr double kStandstillMps = 0.05;
// A good plan made while the laws held the car (target below kCreepMps) is not kept over a
// failed new one once their target has risen by more than this [m/s].
constexpr double kReplanSpeedRiseMps = 1.0;
// The SDL: the car stops its front this far before its standoff point [m]; the lane ahead is tested for
// blockages this far beyond the braking distance [m] (the sensor's range is what limits it).
constexpr double kBlockStopMarginM = 0.5;
constexpr double kBlockWatchM = 40.0;
// An escape replaced mid-way looks for the obstacle from this far behind the car [m].
constexpr double kBlockBehindM = 15.0;
// Dodge into the opposite lane only if no car coming the other way (heading within this
// angle [rad] of the opposite of ours) is within oncoming_clear_m ahead.
constexpr double kFollowerHeadingRad = 1.0;
// ... and nobody heading elsewhere (crossing, turning) within this distance [m].
constexpr double kCloseByM = 25.0;

// A bend whose curvature exceeds the car's largest (tan(phi_max) / L) by this factor cannot
// be followed even approximately: the MDL goal is put beyond it. Measured on 40 Krems trips:
// 1.5 gives the smallest tail of lateral deviation (p99.9 1.9 m, against 4.3 m with 0.9 and
// 1.5 m without the rule, whose p99 is worse: 0.35 against 0.25 m).
constexpr double kUnreachableCurvatureFactor = 1.5;
// Rule 8 (lane exits). A body corner leaves its lane where it gets closer to a car centred in
// the lane beside than this (tiji::lane_exits): how far either may stray from its nominal
// path (the corridor's centreline, the lane's) [m].
constexpr double kLaneExitTrackingM = 0.2;
// The front holds this far before the point where the body starts to leave its lane [m].
constexpr double kLaneExitHoldMarginM = 1.0;
// ... or up to this much further back, out of the sweeps of the lanes beside [m].
constexpr double kLaneExitHoldBackM = 25.0;
// A corridor this little curved holds a car that stops there on it [1/m] (a 50 m radius).
constexpr double kStraightCurvature = 0.02;
// A guard found clear is final once the front is this close to its hold [m].
constexpr double kLaneExitCommitM = 1.5;
// Added to the time we need through the stretch [s].
constexpr double kLaneExitSlackS = 1.0;
// Others' bodies are predicted along their itineraries this far at most [m].
constexpr double kLaneExitReachM = 80.0;
// Each body is grown by this in the sweep test (twice this between the two) [m].
constexpr double kLaneExitClearanceM = 0.25;
// A state is moved on by its speed for at most this long since its stamp [s] (a car fallen
// silent is not driven on for the picture's whole memory).
constexpr double kLaneExitExtrapolateS = 2.0;
// Below this speed a car counts as standing for the lane-exit rule [m/s].
constexpr double kLaneExitStandingMps = 0.3;
// Announced routes longer than this are not used for predictions (our bound, not the sample's).
constexpr std::size_t kMaxPredictedRouteEdges = 512;

const kinematics::CarParams & checked(const kinematics::CarParams & car,
                                      const OnboardParams & params)
{
  auto differs = [](double a, double b) { return std::abs(a - b) > 1e-9; };
  if (differs(car.length_m, params.length_m) || differs(car.width_m, params.width_m) ||
      differs(car.rear_axle_offset_m, params.rear_axle_offset_m) ||
      differs(car.a_max_mps2, params.a_max_mps2)) {
    throw std::invalid_argument(
      "Onboard: OnboardParams length/width/rear_axle_offset/a_max differ from the car model's");
  }
  return car;
}

kinematics::CarParams with_speed_bound(kinematics::CarParams car, double v_max_mps)
{
  car.v_max_mps = v_max_mps;
  return car;
}

// CPU time of the calling thread [ms]: the cost of a plan without the time the process was
// preempted (a shared core's 4 ms time slice would otherwise dominate the tail).
double thread_cpu_ms()
{
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

tiji::Params without_splits(tiji::Params p)
{
  p.split_max = 1;
  return p;
}

tiji::Params onboard_budget(tiji::Params p, const OnboardParams & params)
{
  p.i_max = std::min(p.i_max, params.plan_iterations_max);
  return p;
}

template <typename T>
double percentile(std::vector<T> v, double q)
{
  if (v.empty()) {
    return 0.0;
  }
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The corridor arc length where a corridor reaches itinerary arc length s, from its table of
// itinerary arc lengths every kTableStepM (tiji::itinerary_s_along, non-decreasing): the first
// corridor point that has reached s.
double corridor_s_in(const std::vector<double> & table, double s_m)
{
  const auto it = std::lower_bound(table.begin(), table.end(), s_m);
  if (it == table.begin()) {
    return 0.0;
  }
  if (it == table.end()) {
    return static_cast<double>(table.size() - 1) * kTableStepM;
  }
  const auto j = static_cast<std::size_t>(it - table.begin());
  const double span = table[j] - table[j - 1];
  const double f = span > 1e-9 ? (s_m - table[j - 1]) / span : 1.0;
  return (static_cast<double>(j - 1) + f) * kTableStepM;
}

// Its inverse: the itinerary arc length a corridor has reached at corridor arc length cs.
double itinerary_s_in(const std::vector<double> & table, double corridor_s_m)
{
  const double x = std::max(0.0, corridor_s_m) / kTableStepM;
  const auto i = std::min(static_cast<std::size_t>(x), table.size() - 1);
  const std::size_t j = std::min(i + 1, table.size() - 1);
  const double f = std::clamp(x - static_cast<double>(i), 0.0, 1.0);
  return (1.0 - f) * table[i] + f * table[j];
}

}  // namespace

tiji::Corridor vehicle_corridor(const map::Itinerary & itinerary, const map::StopLineParams & lines)
{
  tiji::CorridorOptions options;
  static_cast<map::RoundingOptions &>(options) = map::driven_rounding(lines);
  const tiji::Corridor base = tiji::corridor_from_itinerary(
    itinerary, 0.0, std::numeric_limits<double>::infinity(), options);
  std::vector<core::Vec2> points = base.points();
  std::vector<double> widths;
  widths.reserve(points.size());
  double s = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    s += i == 0 ? 0.0 : (points[i] - points[i - 1]).norm();
    widths.push_back(base.lane_width_m(s));
  }
  const core::Vec2 end = points.back();
  const core::Vec2 dir = (end - points[points.size() - 2]).normalized();
  for (double d = 1.0; d <= kCorridorExtensionM; d += 1.0) {
    points.push_back(end + d * dir);
    widths.push_back(widths.back());
  }
  return tiji::Corridor(std::move(points), std::move(widths));
}

Onboard::Onboard(const map::CityMap & city, const scenario::Trip & trip,
                 const OnboardParams & params, const kinematics::CarParams & car,
                 const tiji::Params & tiji)
: city_(city),
  trip_(trip),
  params_(params),
  car_params_(with_speed_bound(checked(car, params), trip.v_max_mps)),
  itinerary_(city, trip.route),
  setup_(vehicle_corridor(itinerary_, city.stop_line_params()), car_params_,
         onboard_budget(tiji, params)),
  plain_solver_(tiji::Solver(car_params_, without_splits(onboard_budget(tiji, params)))),
  ownership_(params.owners),
  platooning_(trip.vehicle_id, !trip.dynamic_obstacle, params.platoon)
{
  tiji_params_ = onboard_budget(tiji, params);
  picture_.set_self(trip.vehicle_id);
  build_route_tables();
  const tiji::Corridor & corridor = setup_.corridor();
  const auto & lanes = itinerary_.lanes();
  const double first_lane_start = lanes.empty() ? 0.0 : lanes.front().begin_s_m;
  s_start_ = std::min(first_lane_start + 0.5 * params_.length_m + 0.5, itinerary_.length_m());
  s_goal_ = goal_s();
  // The car stands on the corridor with its body centre at s_start_, steering as the lane.
  const double centre_ahead = 0.5 * params_.length_m - params_.rear_axle_offset_m;
  cs_ = std::max(0.0, corridor_s_of(s_start_) - centre_ahead);
  const core::Vec2 p0 = corridor.position(cs_);
  car_.x_m = p0.x();
  car_.y_m = p0.y();
  car_.theta_rad = corridor.heading_rad(cs_);
  car_.phi_rad = std::clamp(std::atan(car_params_.wheelbase_m * corridor.curvature_1pm(cs_)),
                            -car_params_.phi_max_rad, car_params_.phi_max_rad);
  car_.v_mps = 0.0;
  s_ = itinerary_.project(body_centre(), s_start_ - kProgressAheadM, s_start_ + kProgressAheadM);
  passes_ = make_passes();
}

double Onboard::goal_s() const
{
  const auto & lanes = itinerary_.lanes();
  if (lanes.empty()) {
    return std::max(s_start_, itinerary_.length_m() - 0.5 * params_.length_m);
  }
  // The front at the lane's end, or, where that is a crossroad, at its stop line
  // (scenario::goal_setback_m; Krems 139, N = 100 seed 5: a car turning there touched an agent
  // arriving at the end of lane 424).
  const auto & last = lanes.back();
  const double setback = scenario::goal_setback_m(city_, last.tg_edge, params_.length_m).value_or(0.0);
  return std::max(s_start_, last.end_s_m - setback - 0.5 * params_.length_m);
}

void Onboard::build_route_tables()
{
  const tiji::Corridor & corridor = setup_.corridor();
  itinerary_s_table_ = tiji::itinerary_s_along(corridor, itinerary_, kTableStepM);
  // The speed bound of the lateral-acceleration limit along the itinerary, from the curvature
  // of the corridor (the path the car drives) and of the itinerary (kept: the bound of the
  // 1-D laws before the car model, never raised).
  const auto n = static_cast<std::size_t>(itinerary_.length_m() / kTableStepM) + 2;
  turn_speed_table_.clear();
  turn_speed_table_.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = std::min(static_cast<double>(i) * kTableStepM, itinerary_.length_m());
    const double cs = corridor_s_of(s);
    const double kappa = std::max(std::abs(itinerary_.curvature(s)),
                                  corridor.max_abs_curvature_1pm(cs - 1.0, cs + 1.0));
    turn_speed_table_.push_back(kappa > 1e-6 ? std::sqrt(params_.lateral_accel_mps2 / kappa)
                                             : std::numeric_limits<double>::infinity());
  }
  lane_exit_guards_ = make_lane_exit_guards();
  way_in_guards_.clear();
  for (const auto & c : itinerary_.crossroads()) {
    if (city_.tg().node(c.node).is_crossroad()) {
      way_in_guards_.emplace(c.entry_s_m, make_way_in_guard(c));
    }
  }
  counters_.lane_exits += static_cast<int>(lane_exit_guards_.size());
  for (const auto & g : lane_exit_guards_) {
    counters_.lane_exit_holds_unclear += g.hold_clear ? 0 : 1;
  }
}

std::vector<Onboard::LaneExitGuard> Onboard::make_lane_exit_guards() const
{
  const tiji::Corridor & corridor = setup_.corridor();
  const kinematics::Footprint body = kinematics::Footprint::from(car_params_);
  const double ahead = params_.length_m - params_.rear_axle_offset_m;  // rear axle to front
  std::vector<map::Itinerary::CrossroadPass> boxes;
  for (const auto & c : itinerary_.crossroads()) {
    if (city_.tg().node(c.node).is_crossroad()) {
      boxes.push_back(c);
    }
  }
  // A box is the region the owner's slots keep for one car at a time (what may_enter and the
  // owners use: from the connector's start to its end); a car whose body is in it must not
  // stop there.
  auto in_box = [&](double front_s) -> const map::Itinerary::CrossroadPass * {
    for (const auto & b : boxes) {
      // ... nor so close past it that the car behind us would have to stop in it.
      if (front_s > b.entry_s_m && front_s - 2.0 * params_.length_m - params_.min_gap_m < b.exit_s_m) {
        return &b;
      }
    }
    return nullptr;
  };
  std::vector<LaneExitGuard> guards;
  BesideExits beside_exits;  // by lane beside ours, made the first time a guard needs them
  for (const tiji::LaneExit & exit : tiji::lane_exits(corridor, itinerary_, itinerary_s_table_, kTableStepM,
                                                      body, kLaneExitTrackingM)) {
    LaneExitGuard g;
    g.s_begin_m = itinerary_s_of(exit.cs_begin_m);
    g.s_end_m = itinerary_s_of(exit.cs_end_m);
    if (g.s_begin_m - params_.rear_axle_offset_m >= goal_s() - 0.5 * params_.length_m - 1e-6) {
      continue;  // past the goal: the corridor's straight extension
    }
    // Crossroad turns leave the lane by design: a stretch the body drives partly inside a
    // box is the owner's (its slots keep the others out), not ours.
    const bool crossroads = std::any_of(boxes.begin(), boxes.end(), [&](const auto & b) {
      return g.s_begin_m - params_.rear_axle_offset_m < b.exit_s_m && g.s_end_m + ahead > b.entry_s_m;
    });
    if (crossroads) {
      continue;
    }
    // Hold where our body is also clear of what the cars of the lanes beside sweep at their
    // own lane exits here (a narrow bend has room for one car: the two cars that meet there
    // must each wait outside the other's sweep, or both would wait for ever).
    const std::vector<kinematics::PlacedFootprint> beside = swept_beside(exit, body, beside_exits);
    // ... and of our own sweep where it comes back (a turn loop's way out runs beside, or
    // across, the lane it came in by): a car that follows another into a dead end waits where
    // the leader's loop does not reach (Krems 431, seed 5: it stood 4 m before its loop, in
    // the way of the leader coming out).
    // Its way back into the lane counts too: the car is back within its lane's margin there,
    // not yet on its centre (at 431, 0.7 m off it, 2 m past the stretch).
    g.sweep = tiji::bodies_along(corridor, exit, body, kTableStepM);
    // Our body on the way on from every place tested below, placed once (on the grid of the
    // tested places, which step back from the stretch's start).
    const double cs_back = std::max(0.0, exit.cs_begin_m - kLaneExitHoldBackM);
    const double to = std::min(corridor.length_m(), exit.cs_end_m + 2.0 * params_.length_m);
    std::vector<double> way_on_cs;
    std::vector<kinematics::PlacedFootprint> way_on;
    for (double m = std::floor((cs_back + params_.length_m + 1.0 - exit.cs_begin_m) / kTableStepM);
         exit.cs_begin_m + m * kTableStepM <= to; m += 1.0) {
      const double cs_j = exit.cs_begin_m + m * kTableStepM;
      const core::Vec2 p = corridor.position(cs_j);
      way_on_cs.push_back(cs_j);
      way_on.push_back({body, p.x(), p.y(), corridor.heading_rad(cs_j)});
    }
    auto clear_of_own_sweep = [&](const kinematics::PlacedFootprint & here, double cs) {
      const auto from = std::lower_bound(way_on_cs.begin(), way_on_cs.end(), cs + params_.length_m + 1.0 - 1e-9);
      return std::none_of(way_on.begin() + (from - way_on_cs.begin()), way_on.end(), [&](const auto & there) {
        return kinematics::footprints_overlap(here, there, kLaneExitClearanceM);
      });
    };
    // ... and before the corridor starts to turn: a car that stops in a turn tighter than it
    // can take stands where its plan put it, not on the corridor's arc. Clear of the lanes
    // beside matters more than straight: where nothing within reach is both, the first clear
    // place; where nothing is clear, the farthest back (counted: a pair of cars may then wait
    // for each other).
    std::optional<double> cs_clear;
    std::optional<double> cs_both;
    // A sweep that comes back near itself (a loop): cars ahead of us on it are not kept apart
    // by following them, since its way out passes where we are on its way in.
    for (double cs = std::max(0.0, exit.cs_begin_m - 1.0); cs <= exit.cs_end_m && !g.comes_back;
         cs += kTableStepM) {
      const core::Vec2 p = corridor.position(cs);
      g.comes_back = !clear_of_own_sweep({body, p.x(), p.y(), corridor.heading_rad(cs)}, cs);
    }
    for (double cs = exit.cs_begin_m; cs >= cs_back && !cs_both; cs -= kTableStepM) {
      const core::Vec2 p = corridor.position(cs);
      const kinematics::PlacedFootprint here{body, p.x(), p.y(), corridor.heading_rad(cs)};
      const bool clear = clear_of_own_sweep(here, cs) && std::none_of(beside.begin(), beside.end(), [&](const auto & b) {
        return kinematics::footprints_overlap(here, b, kLaneExitClearanceM + kLaneExitTrackingM);
      });
      const bool straight =
        corridor.max_abs_curvature_1pm(cs - params_.rear_axle_offset_m, cs + ahead) < kStraightCurvature;
      if (clear && !cs_clear) {
        cs_clear = cs;
      }
      if (clear && straight) {
        cs_both = cs;
      }
    }
    g.hold_clear = cs_clear.has_value();
    const double cs_hold = cs_both ? *cs_both : cs_clear ? *cs_clear : cs_back;
    g.hold_front_s = itinerary_s_of(cs_hold) + ahead - kLaneExitHoldMarginM;
    // Never hold with the body in a box: decide before its stop line instead.
    for (const auto * b = in_box(g.hold_front_s); b != nullptr; b = in_box(g.hold_front_s)) {
      g.hold_front_s = stop_point_s(*b);
      g.hold_at_pass = b->node;
    }
    g.v_limit_mps = stretch_speed_mps(g);
    bound_sweep(g);
    guards.push_back(std::move(g));
  }
  return guards;
}

double Onboard::stretch_speed_mps(const LaneExitGuard & g) const
{
  double v = trip_.v_max_mps;
  for (double s = g.s_begin_m; s <= g.s_end_m + params_.length_m; s += kTableStepM) {
    v = std::min(v, turn_speed_mps(s));
  }
  return v;
}

void Onboard::bound_sweep(LaneExitGuard & g)
{
  core::Vec2 lo{1e18, 1e18};
  core::Vec2 hi{-1e18, -1e18};
  for (const auto & b : g.sweep) {
    for (const core::Vec2 & c : b.body.corners(b.x_m, b.y_m, b.theta_rad)) {
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
  }
  g.centre = 0.5 * (lo + hi);
  g.radius_m = 0.5 * (hi - lo).norm();
}

Onboard::LaneExitGuard Onboard::make_way_in_guard(const map::Itinerary::CrossroadPass & where) const
{
  const tiji::Corridor & corridor = setup_.corridor();
  const double stop_s = stop_point_s(where);
  tiji::LaneExit way;
  way.cs_begin_m = std::clamp(rear_cs_for_front(stop_s), 0.0, corridor.length_m());
  way.cs_end_m = std::clamp(corridor_s_of(where.exit_s_m + params_.rear_axle_offset_m), way.cs_begin_m,
                            corridor.length_m());
  LaneExitGuard g;
  g.s_begin_m = itinerary_s_of(way.cs_begin_m);
  g.s_end_m = itinerary_s_of(way.cs_end_m);
  g.hold_front_s = stop_s;
  g.hold_at_pass = where.node;
  g.v_limit_mps = stretch_speed_mps(g);
  g.sweep = tiji::bodies_along(corridor, way, kinematics::Footprint::from(car_params_), kTableStepM);
  bound_sweep(g);
  return g;
}

std::optional<std::uint32_t> Onboard::uncontrolled_in_way_in(const Pass & pass, double now_s,
                                                             const std::optional<Leader> & lead)
{
  const auto g = way_in_guards_.find(pass.where.entry_s_m);
  if (g == way_in_guards_.end()) {
    return std::nullopt;
  }
  const std::optional<std::uint32_t> other = lane_exit_blocker(g->second, now_s, lead, true);
  if (other && stood_with_us_s(*other, now_s) >= kStandoffS) {
    return std::nullopt;
  }
  return other;
}

std::vector<Onboard::BesideExit> Onboard::exits_on_lane(std::uint32_t e, const kinematics::Footprint & body) const
{
  const auto & tg = city_.tg();
  // The lanes a trip may drive before and after lane e (none past a dead end; no U-turns nor
  // turn loops, as trips are drawn): a corridor's bend near a crossroad depends on the turn
  // there. With the lane alone, the holds of two cars meeting at a narrow bend 18 m past
  // Krems 411 were each inside the other's sweep as its trip drove it (N = 150, seed 1): both
  // waited for good.
  auto neighbours = [&](bool before) {
    const map::TgEdge & lane = tg.edge(e);
    const map::TgNode & node = tg.node(before ? lane.from : lane.to);
    std::vector<std::optional<std::uint32_t>> out{std::nullopt};
    if (node.is_crossroad()) {
      for (const std::uint32_t x : before ? node.in_edges : node.out_edges) {
        if (before ? map::is_regular_turn(city_.gg(), tg, x, e) : map::is_regular_turn(city_.gg(), tg, e, x)) {
          out.emplace_back(x);
        }
      }
    }
    return out;
  };
  std::vector<BesideExit> out;
  for (const auto & in : neighbours(true)) {
    for (const auto & on : neighbours(false)) {
      map::Route route;
      if (in) {
        route.edges.push_back(*in);
      }
      route.edges.push_back(e);
      if (on) {
        route.edges.push_back(*on);
      }
      route.nodes = {tg.edge(route.edges.front()).from};
      for (const std::uint32_t x : route.edges) {
        route.nodes.push_back(tg.edge(x).to);
      }
      const map::Itinerary theirs(city_, route);
      if (theirs.points().size() < 2) {
        continue;
      }
      // Lane e's span on this itinerary: only the sweeps of a car on e are beside us.
      const auto stretch = std::find_if(theirs.lanes().begin(), theirs.lanes().end(),
                                        [&](const auto & l) { return l.tg_edge == e; });
      if (stretch == theirs.lanes().end()) {
        continue;
      }
      const tiji::Corridor c = vehicle_corridor(theirs, city_.stop_line_params());
      const auto table = tiji::itinerary_s_along(c, theirs, kTableStepM);
      for (const tiji::LaneExit & x : tiji::lane_exits(c, theirs, table, kTableStepM, body, kLaneExitTrackingM)) {
        const double mid_cs = 0.5 * (x.cs_begin_m + x.cs_end_m);
        const double mid_s = itinerary_s_in(table, mid_cs);
        if (mid_s >= stretch->begin_s_m && mid_s <= stretch->end_s_m) {
          out.push_back({c.position(mid_cs), tiji::bodies_along(c, x, body, kTableStepM)});
        }
      }
    }
  }
  return out;
}

std::vector<kinematics::PlacedFootprint> Onboard::swept_beside(const tiji::LaneExit & exit,
                                                               const kinematics::Footprint & body,
                                                               BesideExits & known) const
{
  const tiji::Corridor & corridor = setup_.corridor();
  const core::Vec2 here = corridor.position(0.5 * (exit.cs_begin_m + exit.cs_end_m));
  const double s_from = itinerary_s_of(exit.cs_begin_m) - kLaneExitHoldBackM;
  const double s_to = itinerary_s_of(exit.cs_end_m) + kLaneExitHoldBackM;
  std::set<std::uint32_t> lanes;
  for (const auto & lane : itinerary_.lanes()) {
    if (lane.end_s_m >= s_from && lane.begin_s_m <= s_to) {
      const auto & adjacent = city_.tg().edge(lane.tg_edge).adjacent;
      lanes.insert(adjacent.begin(), adjacent.end());
    }
  }
  std::vector<kinematics::PlacedFootprint> out;
  for (const std::uint32_t e : lanes) {
    auto it = known.find(e);
    if (it == known.end()) {
      it = known.emplace(e, exits_on_lane(e, body)).first;
    }
    for (const BesideExit & x : it->second) {
      if ((x.middle - here).norm() <= kLaneExitHoldBackM + 20.0) {
        out.insert(out.end(), x.sweep.begin(), x.sweep.end());
      }
    }
  }
  return out;
}

std::vector<kinematics::PlacedFootprint> Onboard::predicted_bodies(const traffic::KnownVehicle & known,
                                                                   double now_s, double reach_m,
                                                                   const std::set<std::uint32_t> & our_lanes)
{
  const wire::VehicleState & st = *known.state;
  // States give the body centre: a rear-axle offset of half the length centres the footprint.
  const kinematics::Footprint body{st.length_m, st.width_m, 0.5 * st.length_m};
  // Where it says it is, first: a car stopped in its own lane exit is not on its lane's line.
  std::vector<kinematics::PlacedFootprint> out{{body, st.x_m, st.y_m, st.theta_rad}};
  const TheirItinerary * theirs = nullptr;
  if (known.route && known.route->route_seq == st.route_seq) {
    auto it = their_itineraries_.find(st.vehicle_id);
    if (it == their_itineraries_.end() || it->second.route_seq != st.route_seq) {
      // A route is taken only if it is a chain of our TG's lanes (hostile or garbled samples
      // are not); the bound is ours, not the sample's.
      const auto & edges = known.route->edges;
      const auto & tg = city_.tg();
      bool valid = !edges.empty() && edges.size() <= kMaxPredictedRouteEdges;
      for (std::size_t i = 0; valid && i < edges.size(); ++i) {
        valid = edges[i] < tg.num_edges() && (i == 0 || tg.edge(edges[i - 1]).to == tg.edge(edges[i]).from);
      }
      if (valid) {
        map::Route route;
        route.nodes.push_back(tg.edge(edges.front()).from);
        for (const auto e : edges) {
          route.edges.push_back(e);
          route.nodes.push_back(tg.edge(e).to);
        }
        TheirItinerary their{st.route_seq, map::Itinerary(city_, route), std::nullopt, {}};
        try {
          their.corridor = vehicle_corridor(their.itinerary, city_.stop_line_params());
          their.itinerary_s = tiji::itinerary_s_along(*their.corridor, their.itinerary, kTableStepM);
        } catch (const std::invalid_argument &) {
          their.corridor.reset();  // a geometry no corridor is built on: its polygon, then
        }
        it = their_itineraries_.insert_or_assign(st.vehicle_id, std::move(their)).first;
      } else {
        their_itineraries_.erase(st.vehicle_id);
        it = their_itineraries_.end();
      }
    }
    if (it != their_itineraries_.end()) {
      theirs = &it->second;
    }
  }
  const double age = std::clamp(now_s - st.stamp_s, 0.0, kLaneExitExtrapolateS);
  const double moved = st.v_mps * age;
  const double reach = std::clamp(reach_m, 0.0, kLaneExitReachM);
  if (theirs != nullptr && std::isfinite(st.s_m)) {
    const map::Itinerary & route = theirs->itinerary;
    const double s0 = std::clamp(st.s_m + moved, 0.0, route.length_m());
    // Where it turns into one of our lanes it goes our way ahead of us: from there the car
    // following law keeps us apart, as from the cars already on them.
    double s_end = std::min(s0 + reach, route.length_m());
    for (const auto & lane : route.lanes()) {
      if (lane.end_s_m > s0 && lane.begin_s_m < s_end && our_lanes.count(lane.tg_edge) > 0) {
        s_end = std::max(s0, lane.begin_s_m);
        break;
      }
    }
    if (!theirs->corridor) {
      for (double d = 0.0; s0 + d <= s_end + 1e-9; d += 1.0) {
        const double s = std::min(s0 + d, route.length_m());
        const core::Vec2 p = route.position(s);
        out.push_back({body, p.x(), p.y(), route.heading_rad(s)});
        if (s >= route.length_m()) {
          break;
        }
      }
      return out;
    }
    // On the line it drives, not on its lanes' polygon: near a corner the two are up to a
    // couple of metres apart (Krems 139: an agent standing at its stop line was 1.5 m from
    // its polygon pose, which a dynamic obstacle's lane-exit sweep touched; the obstacle held
    // for good, and the agent gave way to it). The corridor is its rear axle's path; the
    // states' s is the body centre's, which is `ahead` further on.
    const tiji::Corridor & corridor = *theirs->corridor;
    const double rear_offset = std::clamp(params_.rear_axle_offset_m, 0.0, 0.5 * st.length_m);
    const double ahead = 0.5 * st.length_m - rear_offset;
    const kinematics::Footprint on_axle{st.length_m, st.width_m, rear_offset};
    const double cs0 = std::max(0.0, corridor_s_in(theirs->itinerary_s, s0) - ahead);
    const double cs_end = std::max(cs0, corridor_s_in(theirs->itinerary_s, s_end) - ahead);
    for (double cs = cs0; cs <= cs_end + 1e-9; cs += 1.0) {
      const core::Vec2 p = corridor.position(cs);
      out.push_back({on_axle, p.x(), p.y(), corridor.heading_rad(cs)});
    }
    return out;
  }
  const core::Vec2 dir{std::cos(st.theta_rad), std::sin(st.theta_rad)};
  const core::Vec2 at = core::Vec2{st.x_m, st.y_m} + moved * dir;
  for (double d = 0.0; d <= reach + 1e-9; d += 1.0) {
    const core::Vec2 p = at + d * dir;
    out.push_back({body, p.x(), p.y(), st.theta_rad});
  }
  return out;
}

std::optional<std::uint32_t> Onboard::lane_exit_blocker(const LaneExitGuard & guard, double now_s,
                                                        const std::optional<Leader> & lead,
                                                        bool uncontrolled_only)
{
  // How long we are there at most: to the stretch's end at its turn bound, slowed by half
  // again, plus a margin (a car that holds starts from standstill).
  const double rear_axle_s = rear() + params_.rear_axle_offset_m;
  const double to_end = std::max(0.0, guard.s_end_m - rear_axle_s);
  const double window_s =
    1.5 * priority::fastest_travel(to_end, v_, std::max(guard.v_limit_mps, 1.0), params_.a_max_mps2).time_s +
    kLaneExitSlackS;
  // The lanes we drive up to the stretch's end: cars on them go our way in our lane, and the
  // car-following law keeps us apart (ahead of us they are our leaders, behind us we are theirs).
  std::set<std::uint32_t> our_lanes;
  for (const auto & lane : itinerary_.lanes()) {
    if (lane.end_s_m >= rear() && lane.begin_s_m <= guard.s_end_m + params_.length_m) {
      our_lanes.insert(lane.tg_edge);
    }
  }
  // The cache follows the picture: cars it no longer has are dropped from it.
  for (auto it = their_itineraries_.begin(); it != their_itineraries_.end();) {
    it = picture_.find(it->first) ? std::next(it) : their_itineraries_.erase(it);
  }
  static const std::set<std::uint32_t> kNoLanes;
  const core::Vec2 heading{std::cos(car_.theta_rad), std::sin(car_.theta_rad)};
  for (const auto & [id, known] : picture_.vehicles()) {
    if (id == trip_.vehicle_id || !known.on_road() || now_s - known.received_s > kBoxMemoryS ||
        (uncontrolled_only && !known.dynamic_obstacle())) {
      continue;
    }
    const wire::VehicleState & st = *known.state;
    if (!std::isfinite(st.x_m) || !std::isfinite(st.y_m) || !std::isfinite(st.v_mps) ||
        !std::isfinite(st.theta_rad)) {
      continue;  // the picture keeps only checked samples; this guards our own arithmetic
    }
    // ... but only while they go our way. One on our lanes that heads against us has turned
    // round at the dead end we drive to, or is turning round there: no car-following law
    // keeps us apart (neither is the other's leader), and its loop sweeps both lanes of the
    // stub (Krems 431, seed 5: an uncontrolled car that followed an agent into a dead end
    // drove into the agent coming out of its loop). It is checked like any other car, over
    // its whole reach (our lanes are not our way for it).
    // Over a loop (guard.comes_back) only the cars behind us are: its way out passes where
    // those ahead of us on its way in are, so we go in once they are out of it.
    const bool on_our_lanes = our_lanes.count(st.tg_edge) > 0;
    if (on_our_lanes || (lead && lead->id == id)) {
      // Our way: along our itinerary where it is (round a bend ahead of us too).
      const core::Vec2 p{st.x_m, st.y_m};
      const double s_there = itinerary_.project(p, rear() - kLaneExitHoldBackM,
                                                guard.s_end_m + params_.length_m + kLaneExitHoldBackM);
      const bool our_way =
        std::abs(core::wrap_angle(itinerary_.heading_rad(s_there) - st.theta_rad)) <= kSameLaneHeadingRad;
      const bool behind = (p - car_.position()).dot(heading) < 0.0;
      if (our_way && (behind || !guard.comes_back)) {
        continue;
      }
    }
    double reach = 0.0;
    if (st.v_mps > kLaneExitStandingMps) {
      // At its speed, or faster if it is speeding up (up to its top speed).
      const double v_top = std::max(st.v_mps, known.route ? known.route->v_max_mps : trip_.v_max_mps);
      const double a = std::clamp(st.a_mps2, 0.0, 5.0);
      reach = std::min(st.v_mps * window_s + 0.5 * a * window_s * window_s, v_top * window_s) + 2.0;
    } else if (known.dynamic_obstacle() != trip_.dynamic_obstacle ? known.dynamic_obstacle()
                                                                  : id < trip_.vehicle_id) {
      // It may set off as we do, and goes first: uncontrolled vehicles before agents (as at
      // crossroads, rule 2: agents give way to them there), else the lower id.
      const double a = known.route ? known.route->a_max_mps2 : params_.a_max_mps2;
      reach = 0.5 * std::clamp(a, 0.5, 5.0) * window_s * window_s;
    }
    const double far = std::hypot(st.x_m - guard.centre.x(), st.y_m - guard.centre.y());
    if (far > guard.radius_m + std::min(reach, kLaneExitReachM) + st.v_mps * kLaneExitExtrapolateS + 10.0) {
      continue;
    }
    for (const auto & theirs : predicted_bodies(known, now_s, reach, on_our_lanes ? kNoLanes : our_lanes)) {
      const double reach_m = 0.5 * std::hypot(theirs.body.length_m, theirs.body.width_m) +
                             guard.radius_m + 2.0 * kLaneExitClearanceM;
      if (std::hypot(theirs.x_m - guard.centre.x(), theirs.y_m - guard.centre.y()) > reach_m) {
        continue;
      }
      for (const auto & ours : guard.sweep) {
        if (kinematics::footprints_overlap(ours, theirs, kLaneExitClearanceM)) {
          return id;
        }
      }
    }
  }
  return std::nullopt;
}

std::vector<Onboard::Pass> Onboard::make_passes() const
{
  std::vector<Pass> passes;
  for (const auto & c : itinerary_.crossroads()) {
    if (city_.tg().node(c.node).is_crossroad()) {
      Pass pass;
      pass.where = c;
      // The same curvature bound as the speed law in step(), over the whole body's passage.
      pass.v_limit_mps = trip_.v_max_mps;
      for (double s = c.entry_s_m; s <= c.exit_s_m + params_.length_m; s += 0.5) {
        pass.v_limit_mps = std::min(pass.v_limit_mps, turn_speed_mps(s));
      }
      passes.push_back(pass);
    }
  }
  return passes;
}

double Onboard::turn_speed_mps(double s_m) const
{
  // The slower of the two table entries around s (the tables sample every kTableStepM).
  const double x = std::clamp(s_m, 0.0, itinerary_.length_m()) / kTableStepM;
  const auto i = std::min(static_cast<std::size_t>(x), turn_speed_table_.size() - 1);
  const std::size_t j = std::min(i + 1, turn_speed_table_.size() - 1);
  return std::min(turn_speed_table_[i], turn_speed_table_[j]);
}

double Onboard::corridor_s_of(double s_m) const { return corridor_s_in(itinerary_s_table_, s_m); }

double Onboard::itinerary_s_of(double corridor_s_m) const
{
  return itinerary_s_in(itinerary_s_table_, corridor_s_m);
}

core::Vec2 Onboard::body_centre() const
{
  const double ahead = 0.5 * params_.length_m - params_.rear_axle_offset_m;
  return {car_.x_m + ahead * std::cos(car_.theta_rad), car_.y_m + ahead * std::sin(car_.theta_rad)};
}

OnboardCounters Onboard::counters() const
{
  OnboardCounters c = counters_;
  c.plan_time_median_ms = percentile(plan_times_ms_, 0.5);
  c.plan_time_p99_ms = percentile(plan_times_ms_, 0.99);
  c.plan_time_max_ms = plan_times_ms_.empty()
                         ? 0.0
                         : *std::max_element(plan_times_ms_.begin(), plan_times_ms_.end());
  if (sdl_) {
    c.scans = sdl_->scans();
    c.escape_plan_median_ms = percentile(sdl_->escape_times_ms(), 0.5);
    c.escape_plan_p99_ms = percentile(sdl_->escape_times_ms(), 0.99);
  }
  return c;
}

priority::Travel Onboard::fastest_to_entry(const Pass & pass) const
{
  // The speed laws hold the front to the envelope sqrt(v_limit^2 + 2 b d) at distance d
  // before the region (see speed_law), so this is the earliest arrival they allow.
  return priority::fastest_travel(std::max(0.0, room_to(pass.where.entry_s_m)), v_,
                                  trip_.v_max_mps, params_.a_max_mps2, pass.v_limit_mps,
                                  params_.plan_brake_fraction * params_.a_max_mps2);
}

double Onboard::slot_pace_mps(const Pass & pass, double t_left_s) const
{
  const double to_entry = std::max(0.0, room_to(pass.where.entry_s_m));
  const double b = params_.plan_brake_fraction * params_.a_max_mps2;
  auto arrival = [&](double v) {
    return priority::fastest_travel(to_entry, v, trip_.v_max_mps, params_.a_max_mps2,
                                    pass.v_limit_mps, b)
      .time_s;
  };
  // Paced to arrive kSlotPaceMarginS after the slot opens, so that the check of may_enter
  // (not even the fastest approach may be early) passes when the car is on time.
  t_left_s += kSlotPaceMarginS;
  if (arrival(0.0) < t_left_s) {
    return 0.0;  // early even from a standstill
  }
  // The arrival time falls with the speed now: bisection for the one that arrives at t_left.
  double lo = 0.0;
  double hi = trip_.v_max_mps;
  if (arrival(hi) >= t_left_s) {
    return hi;
  }
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (lo + hi);
    (arrival(mid) >= t_left_s ? lo : hi) = mid;
  }
  return lo;
}

double Onboard::clear_time_s(const Pass & pass) const
{
  const double through = std::min(room_to(pass.where.exit_s_m + params_.length_m),
                                  pass.where.exit_s_m - pass.where.entry_s_m + params_.length_m);
  // No faster than the pass's turn bound at the entry: a turning car is not credited with a
  // full-speed approach its laws do not allow.
  const auto arrive = fastest_to_entry(pass);
  return arrive.time_s + priority::fastest_travel(std::max(0.0, through),
                                                  std::min(arrive.end_speed_mps, pass.v_limit_mps),
                                                  pass.v_limit_mps, params_.a_max_mps2)
                           .time_s;
}

double Onboard::free_flow_s() const
{
  return priority::fastest_travel(s_goal_ - s_start_, 0.0, trip_.v_max_mps, params_.a_max_mps2)
    .time_s;
}

void Onboard::on_state(const wire::VehicleState & state, double now_s)
{
  heard_.insert(state.vehicle_id);
  const auto * known = picture_.find(state.vehicle_id);
  if (!known || !known->state) {
    appeared_s_[state.vehicle_id] = now_s;
  }
  picture_.update(state, now_s);
  const auto * heard = picture_.find(state.vehicle_id);
  if (heard == nullptr || !heard->state || heard->received_s != now_s) {
    return;  // refused (stale, garbled): it says nothing new about standing
  }
  const std::uint32_t id = state.vehicle_id;
  if (const auto a = appeared_s_.find(id); a != appeared_s_.end() && a->second == now_s) {
    standing_since_.erase(id);  // (re)appeared: what it did while unheard is unknown
  }
  const auto stood = standing_since_.find(id);
  if (heard->state->v_mps < kStandingStillMps) {
    standing_since_.emplace(id, heard->state->stamp_s);
  } else if (stood != standing_since_.end()) {
    set_off_[id] = Stand{stood->second, heard->state->stamp_s};
    standing_since_.erase(stood);
  }
}

double Onboard::stood_with_us_s(std::uint32_t id, double now_s) const
{
  const auto stood = standing_since_.find(id);
  const auto * known = picture_.find(id);
  if (!waiting_since_s_ || stood == standing_since_.end() || known == nullptr ||
      now_s - known->received_s > kStandingNewsS) {
    return 0.0;
  }
  return std::max(0.0, now_s - std::max(*waiting_since_s_, stood->second));
}

bool Onboard::set_off_after_standing_with_us(std::uint32_t id, double now_s) const
{
  const auto s = set_off_.find(id);
  return waiting_since_s_ && s != set_off_.end() && now_s - s->second.until_s <= kStandoffSetOffS &&
         s->second.until_s - std::max(*waiting_since_s_, s->second.since_s) >= kStandoffYieldS;
}

void Onboard::on_route(const wire::RouteAnnouncement & route) { picture_.update(route); }

std::optional<wire::CoordinationAck> Onboard::on_order(const wire::CoordinationOrder & order,
                                                       double now_s)
{
  if (trip_.dynamic_obstacle || ended_ ||
      std::find(order.vehicles.begin(), order.vehicles.end(), trip_.vehicle_id) ==
        order.vehicles.end()) {
    return std::nullopt;
  }
  for (auto & pass : passes_) {
    if (pass.where.node != order.crossroad_id || pass.done) {
      continue;
    }
    if (!ownership_.owns(order.owner_id, order.crossroad_id, now_s)) {
      ++counters_.orders_rejected;  // not (or no longer, or not yet known as) its owner
      refused_order_ = RefusedOrder{now_s, order.owner_id, order.crossroad_id, order.order_seq,
                                    ownership_.claim_on(order.crossroad_id)};
      return std::nullopt;
    }
    // Orders are per owner and strictly increasing: an older or repeated one is stale.
    if (pass.order_owner == order.owner_id && order.order_seq <= pass.last_order_seq) {
      return std::nullopt;
    }
    pass.order_owner = order.owner_id;
    pass.last_order_seq = order.order_seq;
    if (!pass.coordinated) {
      pass.coordinated = true;
      pass.order_s = now_s;
      ++counters_.crossroads_ordered;
    }
    pass.conflict = pass.conflict || order.vehicles.size() > 1;
    ++counters_.orders;
    ++counters_.acks;
    wire::CoordinationAck ack;
    ack.vehicle_id = trip_.vehicle_id;
    ack.crossroad_id = order.crossroad_id;
    ack.owner_id = order.owner_id;
    ack.order_seq = order.order_seq;
    ack.stamp_s = now_s;
    ack.accepted = true;
    ack.s_m = s_;
    ack.v_mps = v_;
    return ack;
  }
  return std::nullopt;
}

void Onboard::on_slots(const wire::SlotAssignment & slots, double now_s)
{
  if (trip_.dynamic_obstacle) {
    return;
  }
  for (auto & pass : passes_) {
    if (pass.where.node != slots.crossroad_id || pass.done || pass.committed) {
      continue;
    }
    // Owners stamp their tables in increasing sim time: a table not newer than the one we
    // took from the same owner is a late, reordered or repeated copy.
    const bool stale = (pass.slots_owner == slots.owner_id && slots.stamp_s <= pass.slots_stamp_s) ||
                       slots.order_seq <= pass.min_order_seq;
    if (stale || !ownership_.owns(slots.owner_id, slots.crossroad_id, now_s)) {
      counters_.slot_tables_rejected += stale && slots.stamp_s == pass.slots_stamp_s ? 0 : 1;
      return;
    }
    std::optional<Slot> mine;
    for (const auto & slot : slots.slots) {
      if (slot.vehicle_id == trip_.vehicle_id && !slot.dynamic_obstacle) {
        mine = Slot{slots.owner_id, slots.order_seq, slot.t_entry_s, slot.t_exit_s};
      }
    }
    if (mine && (!(mine->t_exit_s > mine->t_entry_s) || mine->t_entry_s < now_s - kOldestSlotS ||
                 mine->t_entry_s > now_s + kFarthestSlotS)) {
      ++counters_.slot_tables_rejected;  // impossible: the table is not to be trusted
      return;
    }
    pass.slots_owner = slots.owner_id;
    pass.slots_stamp_s = slots.stamp_s;
    for (const auto & slot : slots.slots) {
      if (mine && slot.vehicle_id != trip_.vehicle_id &&
          std::abs(slot.t_entry_s - mine->t_entry_s) < kConflictWindowS) {
        pass.conflict = true;
      }
    }
    if (mine && (!pass.slot || pass.slot->t_entry_s != mine->t_entry_s)) {
      ++counters_.slots;
    }
    pass.slot = mine;
    return;
  }
}

Onboard::Pass * Onboard::next_open_pass()
{
  for (auto & pass : passes_) {
    if (!pass.done && !pass.committed) {
      return &pass;
    }
  }
  return nullptr;
}

Onboard::Pass * Onboard::next_pass()
{
  for (auto & pass : passes_) {
    if (!pass.done) {
      return &pass;
    }
  }
  return nullptr;
}

bool Onboard::spawn_clear(double now_s) const
{
  for (const auto id : spawn_after_) {
    if (heard_.count(id) == 0) {
      return false;  // it has not left the spawn point yet (or we have not heard it)
    }
  }
  const core::Vec2 spawn = itinerary_.position(s_start_);
  for (const auto & [id, v] : picture_.vehicles()) {
    if (!v.on_road()) {
      continue;
    }
    const auto & st = *v.state;
    const core::Vec2 p{st.x_m, st.y_m};
    if ((p - spawn).norm() < params_.spawn_clear_m) {
      return false;
    }
    // We appear standing on the spawn point: a car coming at it must still be able to stop
    // behind us (a car spawned 15 m in front of one doing 10 m/s). Straight-line test, the
    // news aged by its speed; it can only make us wait longer.
    const core::Vec2 heading{std::cos(st.theta_rad), std::sin(st.theta_rad)};
    const core::Vec2 to_spawn = spawn - p;
    const double along = heading.dot(to_spawn);
    const double lateral = std::abs(heading.x() * to_spawn.y() - heading.y() * to_spawn.x());
    const double speed = std::max(0.0, st.v_mps);
    const double stop_m = kinematics::braking_distance(speed, params_.a_max_mps2) +
                          speed * params_.headway_s + speed * std::max(0.0, now_s - st.stamp_s) +
                          params_.min_gap_m + st.length_m + params_.length_m;
    if (along > 0.0 && along < stop_m && lateral < kSameLaneLateralM) {
      return false;
    }
  }
  return true;
}

bool Onboard::start_clear_of_lane_exits(double now_s)
{
  // A trip that starts at (or in) a lane exit is past its hold once it moves, and the guard
  // would be committed unchecked: its departure waits instead (Krems, N = 50 seed 2: a car
  // that spawned 3 m before a bend drove into the sweep of the car coming round it the other
  // way, 21 m away).
  held_by_.reset();
  const double rear_axle_s = rear() + params_.rear_axle_offset_m;
  const auto lead = leader(now_s);
  for (LaneExitGuard & g : lane_exit_guards_) {
    if (g.s_end_m < rear_axle_s || front() < g.hold_front_s - kLaneExitCommitM) {
      continue;
    }
    if (const auto blocker = lane_exit_blocker(g, now_s, lead)) {
      if (!g.waited) {
        g.waited = true;
        ++counters_.lane_exit_waits;
      }
      held_by_ = HeldBy{*blocker, wire::kNone, front()};
      return false;
    }
  }
  return true;
}

std::optional<Onboard::Leader> Onboard::leader(double now_s) const
{
  std::optional<Leader> best;
  double best_key = 0.0;
  const core::Vec2 me = body_centre();
  const tiji::Corridor & corridor = setup_.corridor();
  for (const auto & [id, v] : picture_.vehicles()) {
    if (!v.on_road()) {
      continue;
    }
    // The last reported position, not extrapolated: the car ahead is never assumed further
    // on than it said, however old the news (its braking distance is credited instead).
    const auto & st = *v.state;
    const core::Vec2 p{st.x_m, st.y_m};
    if ((p - me).norm() > params_.follow_range_m + st.length_m) {
      continue;
    }
    // A car that fell silent (its process died, its link broke) has braked to a stop
    // somewhere up to its braking distance beyond where it was last heard: it stays ahead of
    // us until we are past that point, not only past its last pose.
    const bool silent = now_s - st.stamp_s > kSilentLeaderS;
    const double reach = silent ? kinematics::braking_distance(st.v_mps, params_.a_max_mps2) : 0.0;
    // Only ahead of us (a window also keeps a later pass of the same place out).
    const double s_other = itinerary_.project(p, s_ - 1.0 - reach,
                                              s_ + 2.0 * (params_.follow_range_m + st.length_m));
    if (s_other + reach <= s_) {
      continue;
    }
    // In our lane: near our itinerary's polygon, or near our corridor (which rounds the
    // polygon's corners by up to a few metres, as does the car ahead when it follows the
    // same path), heading along it.
    const double lateral = (itinerary_.position(s_other) - p).norm();
    const double dheading =
      std::abs(core::wrap_angle(itinerary_.heading_rad(s_other) - st.theta_rad));
    // A car dodging an obstacle (STATE_DODGE) stands or moves partly in our lane whatever its
    // heading: it is in our way if its body reaches over our lane. One coming our way is
    // taken as standing (the stop law stops us behind it; it is getting out of our lane).
    const bool dodger = st.state == wire::LayerState::STATE_DODGE;
    if (dodger && lateral <= kDodgerLateralM && dheading > kSameLaneHeadingRad) {
      const double rear_s = s_other - 0.5 * st.length_m;
      if (!best || rear_s < best_key) {
        best = Leader{rear_s, 0.0, id};
        best_key = rear_s;
      }
      continue;
    }
    bool in_lane = lateral <= kSameLaneLateralM && dheading <= kSameLaneHeadingRad;
    if (!in_lane) {
      const double cs = corridor_s_of(s_other);
      const auto q = corridor.project(p, cs - 10.0, cs + 10.0);
      in_lane = std::abs(q.lateral_m) <= kSameLaneLateralM &&
                std::abs(core::wrap_angle(corridor.heading_rad(q.s_m) - st.theta_rad)) <=
                  kSameLaneHeadingRad;
    }
    if (!in_lane) {
      continue;
    }
    // Ignore a projection that jumps ahead along a loop of our own itinerary.
    if (s_other - s_ > params_.follow_range_m + st.length_m) {
      continue;
    }
    // The car directly ahead: the nearest rear, a silent car's taken where it may have come
    // to rest (a live car between us and that point is the one we follow).
    const double rear_s = s_other - 0.5 * st.length_m;
    if (!best || rear_s + reach < best_key) {
      best = Leader{rear_s, st.v_mps, id};
      best_key = rear_s + reach;
    }
  }
  return best;
}

void Onboard::withdraw_missed_crossing(double now_s, double dt_s)
{
  // A crossing committed to is normally driven through. But a car held before the region
  // (behind a car that stopped in the box after we committed) can outlast its slot; driving on
  // when the way clears would take the slot of a car crossing then (the Cyclone fault soak of
  // 2026-12-16). Standing or creeping, still able to stop before the entry and no longer able
  // to clear the region before the slot ends, it gives the slot back and decides afresh.
  Pass * pass = next_pass();
  if (trip_.dynamic_obstacle || pass == nullptr || !pass->committed || !pass->slot ||
      v_ >= kCreepMps) {
    return;
  }
  const double room = room_to(pass->where.entry_s_m) - v_ * dt_s;
  if (room <= kinematics::braking_distance(v_, params_.a_max_mps2) ||
      now_s + clear_time_s(*pass) <= pass->slot->t_exit_s) {
    return;
  }
  // The crossings decided with it (see decided_with) are given back with it: the car is
  // before all their regions.
  for (Pass & p : passes_) {
    if (&p < pass || p.done || !p.committed || front() >= p.where.entry_s_m) {
      continue;
    }
    p.committed = false;
    if (p.slot) {
      --counters_.crossings;
      ++counters_.slots_given_up;
      release(p, now_s);
    }
    for (LaneExitGuard & g : lane_exit_guards_) {
      if (g.hold_at_pass == p.where.node) {
        g.committed = false;  // decided with the crossing, so decided again with it
        g.cleared = false;
      }
    }
  }
}

std::vector<Onboard::Pass *> Onboard::decided_with(Pass & open, double dt_s)
{
  // A stop line the car cannot stop before once it is committed to the region before it
  // (two crossroads a few metres apart, measured along the corridor) would be run: such stop
  // lines hold, or are passed, together. So does the next one where the corridor cuts across
  // the region before, so that its stop line lies less than a car length past that region's
  // entry along the corridor (the dogleg of Krems 149/139: 0.3 m): a car waiting there would
  // straddle the entry, its bumper at the next region. Not more: a chain of four crossroads
  // 2 m apart (Krems 5/169/18/4) never had four slots the car could meet at once, and the
  // car stalled before the first; standing before one, a car can stop before the next.
  std::vector<Pass *> together{&open};
  for (auto it = passes_.begin() + (&open - passes_.data()) + 1; it != passes_.end(); ++it) {
    if (it->done || it->committed) {
      break;
    }
    const double stop_s = stop_point_s(it->where);
    const double room = room_to(stop_s) - v_ * dt_s;
    const bool stoppable = room >= kinematics::braking_distance(v_, params_.a_max_mps2) + kDecidedApartM;
    const bool straddles = together.size() == 1 &&
                           corridor_s_of(stop_s) - corridor_s_of(open.where.entry_s_m) < params_.length_m;
    if (stoppable && !straddles) {
      break;
    }
    together.push_back(&*it);
  }
  return together;
}

double Onboard::stop_law(double stop_s, double dt_s) const
{
  // Largest speed from which a planned braking stops the front at stop_s, keeping the
  // distance covered before the next control step in reserve.
  const double room = room_to(stop_s) - v_ * dt_s;
  if (room <= 0.0) {
    return 0.0;
  }
  return std::sqrt(2.0 * params_.plan_brake_fraction * params_.a_max_mps2 * room);
}

std::optional<std::uint32_t> Onboard::others_inside_or_coming(const Pass & pass, double now_s,
                                                              double my_clear_s,
                                                              const std::optional<Leader> & lead) const
{
  const double my_arrive_s = priority::fastest_travel(std::max(0.0, pass.where.entry_s_m - front()),
                                                      v_, trip_.v_max_mps, params_.a_max_mps2)
                               .time_s;
  // Everybody at this crossroad, ourselves included, to tell who leads each queue.
  std::vector<traffic::Approach> here;
  for (const auto & [id, v] : picture_.vehicles()) {
    if (now_s - v.received_s <= kBoxMemoryS) {
      if (auto a = picture_.approach(v, pass.where.node, now_s)) {
        here.push_back(*a);
      }
    }
  }
  wire::RouteStretch mine{pass.where.node, pass.where.in_edge, pass.where.out_edge,
                          pass.where.entry_s_m, pass.where.exit_s_m};
  traffic::Approach self;
  self.vehicle_id = trip_.vehicle_id;
  self.stretch = &mine;
  self.front_to_entry_m = pass.where.entry_s_m - front();
  self.v_mps = v_;
  here.push_back(self);
  for (const auto & entry : here) {
    const traffic::Approach * a = &entry;
    if (a->vehicle_id == trip_.vehicle_id) {
      continue;
    }
    const std::uint32_t id = a->vehicle_id;
    const traffic::KnownVehicle & v = *picture_.find(id);
    if (a->inside) {
      // The car we follow through the crossroad is no conflict: we keep our gap to it.
      if (!(lead && lead->id == id)) {
        return id;
      }
      continue;
    }
    const double v_max = v.route ? v.route->v_max_mps : trip_.v_max_mps;
    const double a_max = v.route ? v.route->a_max_mps2 : params_.a_max_mps2;
    const double their_arrive_s =
      priority::fastest_travel(a->front_to_entry_m, a->v_mps, v_max, a_max).time_s;
    if (their_arrive_s > my_clear_s + 0.5 || !traffic::first_in_lane(*a, here)) {
      continue;  // they cannot reach the region before we are through
    }
    if (!trip_.dynamic_obstacle) {
      // Agents always give way to uncontrolled vehicles (thesis: dynamic obstacles first), but
      // for one that has stood still as long as we have waited here, kStandoffS or more: it
      // waits for something, maybe for us. At Krems 139 an uncontrolled car's lane exit swept
      // within 2 cm of an agent standing at its stop line (a cluster of crossroads 1 m apart,
      // which the stop lines cannot keep clear for every way on), so it held for the agent,
      // which gave way to it: both waited until the run's cut. The agent goes; the
      // uncontrolled car then waits for a car that sets off into its way (its guard, and at
      // crossroads rule 2's exception for an agent that can no longer stop).
      if (v.dynamic_obstacle() && stood_with_us_s(id, now_s) < kStandoffS) {
        return id;
      }
      continue;  // other agents: the owner's slots keep us apart
    }
    if (!v.dynamic_obstacle()) {
      // A dynamic obstacle does not run into an agent that can no longer stop before the
      // region. A waiting agent is no reason to wait: it gives way to us (no deadlock), unless
      // we both have stood a while (the agent then goes: see above), or it set off after that.
      const double stop_m = kinematics::braking_distance(a->v_mps, a_max) + 0.5 * a->v_mps + 2.0;
      const bool standoff = stood_with_us_s(id, now_s) >= kStandoffYieldS ||
                            set_off_after_standing_with_us(id, now_s);
      if (v.state->crossroad_id == pass.where.node &&
          ((a->v_mps > kStandingStillMps && a->front_to_entry_m <= stop_m) || standoff)) {
        return id;
      }
      continue;
    }
    // Between uncontrolled vehicles: first come, first served; near-ties go to the lower id,
    // so two that wait for each other always agree who goes.
    const bool near_tie = std::abs(their_arrive_s - my_arrive_s) < 0.5;
    if (near_tie ? id < trip_.vehicle_id : their_arrive_s < my_arrive_s) {
      return id;
    }
  }
  return std::nullopt;
}

bool Onboard::may_enter(const Pass & pass, double now_s, const std::optional<Leader> & lead,
                        std::optional<std::uint32_t> * gives_way_to, EntryRefusal * refusal)
{
  using Why = EntryRefusal::Why;
  auto refuse = [&](Why why, double a_s = 0.0, double b_s = 0.0) {
    if (refusal != nullptr) {
      refusal->why = why;
      refusal->a_s = a_s;
      refusal->b_s = b_s;
    }
    return false;
  };
  auto nobody_in_the_way = [&](double clear_s) {
    const std::optional<std::uint32_t> other = others_inside_or_coming(pass, now_s, clear_s, lead);
    if (gives_way_to != nullptr) {
      *gives_way_to = other;
    }
    if (other && refusal != nullptr) {
      refusal->other = *other;
      refuse(Why::GivesWay);
    }
    return !other;
  };
  // ... nor, for an agent, an uncontrolled car whose body swings into its way between the stop
  // line and the region's exit by a route that does not take it into the region then (Krems
  // 139: a right turn's swing over the lane beside, 1 m past the stop line; the agent set off
  // into it, N = 100 seed 3). Agents give way to uncontrolled cars.
  auto nobody_in_the_way_in = [&]() {
    const std::optional<std::uint32_t> other = uncontrolled_in_way_in(pass, now_s, lead);
    if (other && gives_way_to != nullptr) {
      *gives_way_to = other;
    }
    if (other && refusal != nullptr) {
      refusal->other = *other;
      refuse(Why::GivesWay);
    }
    return !other;
  };
  const double clear_s = clear_time_s(pass);
  // Do not block the box: there must be room for the whole car beyond the exit.
  if (lead && lead->rear_s < pass.where.exit_s_m + params_.length_m + params_.min_gap_m &&
      lead->v_mps < 1.0) {
    return refuse(Why::BoxBlocked);
  }
  if (trip_.dynamic_obstacle) {
    return nobody_in_the_way(clear_s);
  }
  if (!pass.slot) {
    return refuse(Why::NoSlot);
  }
  const Slot & slot = *pass.slot;
  // A slot is only as good as its owner's hold on the crossroad: an owner whose lease lapsed
  // (crashed, or cut off) or that another has taken over from cannot vouch for it any more.
  if (!ownership_.owns(slot.owner, pass.where.node, now_s)) {
    return refuse(Why::OwnerLapsed);
  }
  const double arrive_s = fastest_to_entry(pass).time_s;
  // Even at full acceleration (within the laws' approach envelope) the front must not reach
  // the region before the slot opens.
  if (now_s + arrive_s < slot.t_entry_s) {
    return refuse(Why::TooEarly, now_s + arrive_s, slot.t_entry_s);
  }
  if (now_s > slot.t_entry_s + params_.entry_slack_s) {
    return refuse(Why::TooLate, now_s, slot.t_entry_s + params_.entry_slack_s);
  }
  if (now_s + clear_s > slot.t_exit_s) {
    return refuse(Why::CannotClear, now_s + clear_s, slot.t_exit_s);
  }
  return nobody_in_the_way(clear_s) && nobody_in_the_way_in();
}

void Onboard::release(Pass & pass, double now_s)
{
  if (!pass.slot) {
    return;
  }
  wire::Release r;
  r.vehicle_id = trip_.vehicle_id;
  r.crossroad_id = pass.where.node;
  r.owner_id = pass.slot->owner;
  r.order_seq = pass.slot->order_seq;
  r.stamp_s = now_s;
  releases_.push_back(r);
  pass.slot.reset();
}

double Onboard::speed_law(double now_s, double dt_s, const std::optional<Leader> & lead)
{
  double v_target = trip_.v_max_mps;
  // Turns: the curvature over the braking distance ahead bounds the speed.
  const double look = kinematics::braking_distance(v_, params_.a_max_mps2) + 10.0;
  for (double ds = 0.0; ds <= look; ds += 2.0) {
    const double v_turn = turn_speed_mps(front() + ds);
    v_target = std::min(v_target, std::sqrt(v_turn * v_turn + 2.0 * params_.plan_brake_fraction *
                                                                params_.a_max_mps2 * ds));
  }
  // ... and along the corridor the rear axle follows, from where it is (this covers the
  // corridor's own arcs, e.g. a U-turn loop, where the itinerary polygon has only a corner).
  const tiji::Corridor & corridor = setup_.corridor();
  for (double ds = 0.0; ds <= look; ds += 1.0) {
    const double kappa = std::abs(corridor.curvature_1pm(cs_ + ds));
    if (kappa > 1e-6) {
      v_target = std::min(v_target, std::sqrt(params_.lateral_accel_mps2 / kappa +
                                               2.0 * params_.plan_brake_fraction *
                                                 params_.a_max_mps2 * ds));
    }
  }
  if (lead) {
    const double stop_s = lead->rear_s - params_.min_gap_m - params_.headway_s * v_ +
                          kinematics::braking_distance(lead->v_mps, params_.a_max_mps2);
    v_target = std::min(v_target, stop_law(stop_s, dt_s));
  }
  platooning_.update(lead ? std::optional<CarAhead>(car_ahead(*lead)) : std::nullopt, now_s);
  if (lead && platooning_.following() && platooning_.leader_id() == lead->id) {
    v_target = std::min(v_target, platoon_speed(*lead));
  }
  Pass * pass = next_pass();
  if (pass && front() < pass->where.entry_s_m) {
    // Approach envelope: reach the region no faster than its turn bound (the arrival models of
    // may_enter, clear_time_s and the owners' slots assume it).
    const double b = params_.plan_brake_fraction * params_.a_max_mps2;
    v_target = std::min(v_target, std::sqrt(pass->v_limit_mps * pass->v_limit_mps +
                                            2.0 * b * std::max(0.0, room_to(pass->where.entry_s_m))));
  }
  // The first crossroad not committed to decides, even while the car is still in the region
  // of the one before: on short lanes a clearing point can lie beyond the next stop line, and
  // that stop line must hold (the car then waits inside the first region, which keeps the
  // others out of it: slower, never unsafe).
  const double brake_m = kinematics::braking_distance(v_, params_.plan_brake_fraction * params_.a_max_mps2);
  // Rule 8: where the corridor takes the body out of its lane on a street, the car goes in
  // only once nobody is, or will be, in its sweep while it is there; it holds before it (or
  // before the stop line of a crossroad in front of it, whose pass must then wait too).
  // Every guard whose hold is within reach is decided, and re-decided each step until the
  // front is at the hold: a sweep found clear from 20 m back is stale once the car has waited
  // behind its leader. Only a car that can no longer stop before the hold keeps going.
  std::set<std::uint32_t> held_at_passes;
  held_by_.reset();
  entry_refusal_.reset();
  const double rear_axle_s = rear() + params_.rear_axle_offset_m;
  for (LaneExitGuard & g : lane_exit_guards_) {
    if (g.committed || g.s_end_m < rear_axle_s) {
      continue;
    }
    if (front() > g.hold_front_s + 1.0) {
      g.committed = true;  // already past the hold (a trip that starts in the bend, a replan)
      continue;
    }
    const double room = room_to(g.hold_front_s);
    if (room > brake_m + v_ * dt_s + 2.0) {
      continue;
    }
    const std::optional<std::uint32_t> blocker = lane_exit_blocker(g, now_s, lead);
    const bool clear = !blocker;
    const bool can_stop = room - v_ * dt_s >= kinematics::braking_distance(v_, params_.a_max_mps2);
    if (clear || (g.cleared && !can_stop)) {
      g.cleared = true;
      g.committed = room <= kLaneExitCommitM || !can_stop;
      continue;
    }
    g.cleared = false;
    if (!g.waited) {
      g.waited = true;
      ++counters_.lane_exit_waits;
    }
    v_target = std::min(v_target, stop_law(g.hold_front_s, dt_s));
    if (!held_by_) {
      held_by_ = HeldBy{*blocker, wire::kNone, g.hold_front_s};
    }
    if (g.hold_at_pass != wire::kNone) {
      held_at_passes.insert(g.hold_at_pass);
    }
  }
  withdraw_missed_crossing(now_s, dt_s);
  Pass * open = next_open_pass();
  if (open) {
    Pass * pass = open;
    const double stop_s = stop_point_s(pass->where);
    const bool deciding = room_to(stop_s) <= brake_m + v_ * dt_s + 2.0;
    const std::vector<Pass *> together = decided_with(*pass, dt_s);
    EntryRefusal refusal;
    refusal.stop_line_of = pass->where.node;
    const bool enter = deciding && std::all_of(together.begin(), together.end(), [&](const Pass * p) {
      refusal.crossroad_id = p->where.node;
      if (held_at_passes.count(p->where.node) > 0) {
        refusal.why = EntryRefusal::Why::HeldAtLaneExit;
        return false;
      }
      std::optional<std::uint32_t> gives_way_to;
      const bool may = may_enter(*p, now_s, lead, &gives_way_to, &refusal);
      if (gives_way_to && !held_by_) {
        held_by_ = HeldBy{*gives_way_to, p->where.node, stop_s};
      }
      return may;
    });
    if (deciding && !enter) {
      entry_refusal_ = refusal;
    }
    if (enter) {
      for (Pass * p : together) {
        p->committed = true;
        // A guard that holds at this stop line is decided with it: a committed crossing is
        // not stopped before its region (its slot would be missed).
        for (LaneExitGuard & g : lane_exit_guards_) {
          g.committed = g.committed || g.hold_at_pass == p->where.node;
        }
        if (p->slot) {
          ++counters_.crossings;
        }
      }
      if (together.size() > 1) {
        ++counters_.crossings_decided_together;
      }
    } else {
      v_target = std::min(v_target, stop_law(stop_s, dt_s));
      for (Pass * p : together) {
        if (p != pass && p->slot && now_s > p->slot->t_entry_s + params_.entry_slack_s) {
          ++counters_.slots_given_up;
          release(*p, now_s);
        }
      }
      if (pass->slot && now_s > pass->slot->t_entry_s + params_.entry_slack_s) {
        ++counters_.slots_given_up;
        release(*pass, now_s);
      } else if (pass->slot && now_s < pass->slot->t_entry_s) {
        // Arrive at the entry no earlier than the slot opens: at the average speed that gets
        // there then (+ 0.5 m/s), or, if higher, at the speed from which the fastest approach
        // the laws allow (full acceleration, then braking to the turn bound) gets there then.
        // The average alone would make every turning car late: it brakes before the region.
        const double to_entry = std::max(0.0, room_to(pass->where.entry_s_m));
        const double t_left = pass->slot->t_entry_s - now_s;
        v_target = std::min(v_target, std::max(to_entry / t_left + 0.5, slot_pace_mps(*pass, t_left)));
      }
    }
  }
  return std::max(0.0, v_target);
}

tiji::DlResult Onboard::solve(const tiji::LocalProblem & local)
{
  // DL-Tiji splits only where plain Tiji fails; once a split attempt has failed too (a corner
  // the car cannot take inside its lane, say), plain Tiji alone until the car is past that
  // goal: one expensive attempt per difficult stretch, not one per period.
  const bool split = cs_ >= split_blocked_until_cs_;
  tiji::DlResult r = (split ? setup_.dl_solver() : plain_solver_)
                       .solve(local.problem, setup_.corridor(), local.s_start_m, local.s_goal_m);
  ++counters_.plans;
  if (r.n_used > 1) {
    ++counters_.plans_split;
  }
  if (!r.success) {
    ++counters_.plan_failures;
    if (split) {
      split_blocked_until_cs_ = local.s_goal_m;
    }
  }
  return r;
}

double Onboard::free_horizon_m(double v_target) const
{
  const tiji::Params & tp = setup_.params();
  const tiji::Corridor & corridor = setup_.corridor();
  const double v_ref = std::max(v_, std::min(v_target, trip_.v_max_mps));
  double horizon =
    std::clamp(v_ref * params_.plan_horizon_s, params_.plan_horizon_min_m, tp.horizon_m);
  if (std::abs(lateral_m_) > kOffLaneM) {
    horizon = std::max(horizon, kRejoinHorizonM);
  }
  // A goal on or just past a bend much tighter than the car can turn is unreachable (Tiji
  // would return a circle): the goal goes two turning radii beyond such a bend.
  const double kappa_max =
    kUnreachableCurvatureFactor * std::tan(car_params_.phi_max_rad) / car_params_.wheelbase_m;
  const double margin = 2.0 / kappa_max;
  const double limit = tp.horizon_m + 2.0 * margin;
  for (double d = 0.0; d <= std::min(horizon + margin, limit); d += kTableStepM) {
    if (std::abs(corridor.curvature_1pm(cs_ + d)) > kappa_max) {
      horizon = std::max(horizon, std::min(d + margin, limit));
    }
  }
  return horizon;
}

void Onboard::replan(double now_s, double v_target)
{
  const tiji::Params & tp = setup_.params();
  const tiji::Corridor & corridor = setup_.corridor();
  const double t0_ms = thread_cpu_ms();
  tiji::DlResult result;
  bool have = false;
  bool fixed = false;
  const Pass * pass = next_pass();
  if (!trip_.dynamic_obstacle && pass && pass->slot && !pass->committed) {
    // CDL (thesis §5.4.4), fixed t_g: the slot is tight (the owner sized it for a car that
    // enters when it opens, at its turn speed), and the laws commit to it only once even the
    // fastest approach could not be early. So the target is the point where the laws decide
    // (the braking distance at the turn speed plus 2 m before the stop line, 1 m into it),
    // at the turn speed, at the time from which the fastest approach enters exactly when the
    // slot opens: there the car commits and drives on at the laws' pace.
    const double v_g = pass->v_limit_mps;
    const double b = params_.plan_brake_fraction * params_.a_max_mps2;
    const double stop_s = stop_point_s(pass->where);
    const double decide_s = stop_s - (kinematics::braking_distance(v_g, b) + 1.0);
    const double to_target = room_to(decide_s);
    const double t_last = priority::fastest_travel(pass->where.entry_s_m - decide_s, v_g,
                                                   trip_.v_max_mps, params_.a_max_mps2, v_g, b)
                            .time_s;
    const double t_g = pass->slot->t_entry_s - t_last - now_s;
    // Early: even the fastest approach the laws allow would be there kCdlEarlyS before that.
    const double earliest = priority::fastest_travel(std::max(0.0, to_target), v_,
                                                     trip_.v_max_mps, params_.a_max_mps2, v_g, b)
                              .time_s;
    if (to_target > 0.5 && to_target < kCdlRangeM && t_g > earliest + kCdlEarlyS &&
        t_g > tp.t_g_min_s) {
      const double target_cs = corridor_s_of(decide_s - 0.5 * params_.length_m) -
                               (0.5 * params_.length_m - params_.rear_axle_offset_m);
      const tiji::LocalProblem local =
        tiji::make_fixed_problem(corridor, car_, target_cs, t_g, v_g, car_params_, cs_);
      ++counters_.plans_fixed;
      result = solve(local);
      have = result.success;  // else the free plan and the slot-timing law take over
      fixed = have;
    }
  }
  if (!have) {
    // MDL: goal horizon ahead (shorter at low speed, which keeps t_g and the cost of a plan
    // bounded, and the plan close to the lane centre), goal speed capped by the laws' target.
    tiji::Params p = tp;
    p.horizon_m = free_horizon_m(v_target);
    result = solve(tiji::make_free_problem(corridor, car_, car_params_, p, cs_, v_target));
  }
  plan_times_ms_.push_back(static_cast<float>(thread_cpu_ms() - t0_ms));
  // A failed plan replaces a good previous one only once that one no longer covers the road
  // ahead (until the next replanning, with margin).
  const double previous_left =
    plan_.distance_m.empty() ? 0.0 : plan_.distance_m.back() - plan_.travelled_m;
  const double needed = std::max(3.0, 2.0 * v_ * params_.replan_period_s);
  // Not either if it was made while the laws held the car and they now let it go: that plan
  // (a stop, then a crawl over many seconds) would hold it on after the release.
  const bool released = plan_.v_target_mps < kCreepMps && v_target > plan_.v_target_mps + kReplanSpeedRiseMps;
  if (!result.success && plan_.success && previous_left > needed &&
      now_s + params_.replan_period_s < plan_.t0_s + plan_.trajectory.back().t_s && !released) {
    return;
  }
  install_plan(std::move(result.trajectory), now_s, result.success, fixed);
  plan_.v_target_mps = v_target;
}

void Onboard::install_plan(kinematics::Trajectory trajectory, double now_s, bool success, bool fixed)
{
  plan_.trajectory = std::move(trajectory);
  plan_.distance_m.assign(plan_.trajectory.size(), 0.0);
  for (std::size_t i = 1; i < plan_.trajectory.size(); ++i) {
    const auto & a = plan_.trajectory[i - 1];
    const auto & b = plan_.trajectory[i];
    plan_.distance_m[i] =
      plan_.distance_m[i - 1] + 0.5 * (a.state.v_mps + b.state.v_mps) * (b.t_s - a.t_s);
  }
  plan_.t0_s = now_s;
  plan_.travelled_m = 0.0;
  plan_.success = success;
  plan_.fixed = fixed;
}

void Onboard::enable_sensor_layer(std::vector<sensing::Shape> world, const SensorLayerParams & params,
                                  std::uint64_t seed)
{
  sdl_.emplace(car_params_, params, std::move(world), seed);
}

double Onboard::stop_point_s(const map::Itinerary::CrossroadPass & where) const
{
  // The map's stop line keeps a standing car clear of the turns that start on the other
  // in-lanes (a turning body swings over the last metres of a lane: run k11e's collision at
  // Krems crossroad 140, 3.4 m short of the connector); never closer than the margin.
  const double margin = where.entry_s_m - params_.stop_margin_m;
  return std::min(margin, where.stop_s_m);
}

double Onboard::rear_cs_for_front(double s_front_m) const
{
  return corridor_s_of(s_front_m - 0.5 * params_.length_m) -
         (0.5 * params_.length_m - params_.rear_axle_offset_m);
}

double Onboard::room_to(double s_front_m) const
{
  // Where the corridor cuts a corner the itinerary's arc length runs ahead of the car's
  // travel: at a dogleg between two crossroads 1 m apart (Krems 149/139) it jumps 4.2 m while
  // the car moves 1 m, onto the second one's entry, and a stop point measured on the
  // itinerary alone came too late (the CI collision of 2026-12-17). The corridor's measure is
  // taken at the front bumper: the bumper reaches the cut before the body centre (s) does.
  // Where the corridor is the longer way round (a U-turn loop) the itinerary's is the shorter.
  const double bumper_cs = cs_ + params_.length_m - params_.rear_axle_offset_m;
  return std::min(s_front_m - front(), corridor_s_of(s_front_m) - bumper_cs);
}

bool Onboard::dodge_window_clear(double range_m) const
{
  const core::Vec2 me = body_centre();
  const core::Vec2 heading{std::cos(car_.theta_rad), std::sin(car_.theta_rad)};
  for (const auto & [id, known] : picture_.vehicles()) {
    if (id == trip_.vehicle_id || !known.on_road()) {
      continue;
    }
    // Where it is now if it kept going (a car that fell silent stays where it would be: the
    // picture forgets it only after kForgetAfterS).
    const double age = std::max(0.0, last_step_s_ - known.received_s);
    const double travel = known.state->v_mps * age;
    const core::Vec2 at{known.state->x_m + travel * std::cos(known.state->theta_rad),
                        known.state->y_m + travel * std::sin(known.state->theta_rad)};
    const core::Vec2 d = at - me;
    const double dist = d.norm();
    const double ahead = d.dot(heading);
    const double aside = std::abs(heading.x() * d.y() - heading.y() * d.x());
    const double turn = std::abs(core::angle_diff(known.state->theta_rad, car_.theta_rad));
    // Cars heading our way in our lane are followers or the leader (which bounds the escape's
    // end); one heading our way but beside our lane ahead is dodging itself, in the lane the
    // escape borrows; a car coming the other way ahead is in that lane too; anything else
    // (crossing, turning) must not be close.
    const bool same_way = turn < kFollowerHeadingRad;
    // Only on our street: within the escape's reach to the left (a car on a parallel street
    // is no conflict, and counting it let two cars on neighbouring streets wait for each other
    // for ever).
    const bool on_our_street = aside <= sdl_->params().left_m + kSameLaneLateralM;
    const bool oncoming =
      !same_way && turn > core::kPi - kFollowerHeadingRad && ahead > 0.0 && on_our_street;
    const bool dodging_ahead = same_way && ahead > 0.0 && aside > kSameLaneLateralM && on_our_street;
    if (((oncoming || dodging_ahead) && dist <= range_m) || (!same_way && dist <= kCloseByM)) {
      return false;
    }
  }
  return true;
}

std::optional<std::size_t> Onboard::closed_route_lane(const Blockage & block) const
{
  // Where the body's front would touch the block.
  const double s_block = itinerary_s_of(block.begin_cs_m) + params_.length_m -
                         params_.rear_axle_offset_m;
  const auto & lanes = itinerary_.lanes();
  for (std::size_t i = 1; i < lanes.size(); ++i) {
    // A block in the crossroad before lane i (its connector) counts as at lane i's mouth.
    if (s_block > lanes[i].end_s_m) {
      continue;
    }
    if (s_block < lanes[i - 1].end_s_m) {
      return std::nullopt;  // in the lane before: a dodge there, or a wait
    }
    // Waiting for an escape, the car's rear would stand standoff + a body length (+ the stop
    // margin) before the block: not yet clear of the crossroad's turns (the lane's clearing
    // point) if the block is at the lane's mouth.
    const double clear_s =
      lanes[i].begin_s_m + city_.crossroad_limits(lanes[i].tg_edge).clear_advance_m;
    const bool at_mouth = s_block - sdl_->params().standoff_m - params_.length_m -
                            kBlockStopMarginM < clear_s;
    if (!at_mouth && !block.open_ended) {
      return std::nullopt;
    }
    const std::uint32_t node = trip_.route.nodes[i];
    for (const auto & p : passes_) {
      if (p.where.node == node && p.where.out_edge == lanes[i].tg_edge && !p.committed && !p.done) {
        return i;
      }
    }
    return std::nullopt;
  }
  return std::nullopt;
}

void Onboard::reroute_around(std::size_t index, double now_s)
{
  const auto & tg = city_.tg();
  const map::Route & old = trip_.route;
  const std::uint32_t closed = old.edges[index];
  const std::uint32_t from = old.nodes[index];  // the crossroad before the closed lane
  const std::uint32_t goal_lane = old.edges.back();
  closed_lanes_.insert(closed);
  if (closed_lanes_.count(goal_lane) != 0) {
    cut_off_ = "the goal lane " + std::to_string(goal_lane) + " is closed";
    return;
  }
  if (!router_) {
    router_.emplace(tg, from, tg.edge(goal_lane).from);
  } else {
    router_->move_start(from);
  }
  for (const auto e : closed_lanes_) {
    router_->set_edge_blocked(e, true);
  }
  const auto way = router_->plan();
  if (!way) {
    cut_off_ = "no way from crossroad " + std::to_string(from) + " to the goal lane " +
               std::to_string(goal_lane) + " around the closed lanes";
    return;
  }
  map::Route route;
  route.nodes.assign(old.nodes.begin(), old.nodes.begin() + static_cast<std::ptrdiff_t>(index) + 1);
  route.edges.assign(old.edges.begin(), old.edges.begin() + static_cast<std::ptrdiff_t>(index));
  route.nodes.insert(route.nodes.end(), way->nodes.begin() + 1, way->nodes.end());
  route.edges.insert(route.edges.end(), way->edges.begin(), way->edges.end());
  route.edges.push_back(goal_lane);
  route.nodes.push_back(tg.edge(goal_lane).to);
  route.cost_m = 0.0;
  for (const auto e : route.edges) {
    route.cost_m += tg.edge(e).length_m;
  }
  // The passes before `from` are the same on both routes and keep their state; from there on
  // the slots are for the old route: given back (the owners order the new one afresh).
  std::vector<Pass> kept;
  for (auto & p : passes_) {
    if (p.where.node == from && p.where.out_edge == closed) {
      break;
    }
    kept.push_back(p);
  }
  // The owner of `from` may still send tables of the round that gave the old slot (before it
  // has our release): the new pass there takes only tables of a later round.
  const Pass turned_off = kept.size() < passes_.size() ? passes_[kept.size()] : Pass{};
  const std::uint64_t old_round = turned_off.slot ? turned_off.slot->order_seq : turned_off.last_order_seq;
  for (std::size_t i = kept.size(); i < passes_.size(); ++i) {
    release(passes_[i], now_s);
  }
  trip_.route = std::move(route);
  itinerary_ = map::Itinerary(city_, trip_.route);
  setup_ = tiji::Setup(vehicle_corridor(itinerary_, city_.stop_line_params()), car_params_, tiji_params_);
  build_route_tables();
  passes_ = make_passes();
  for (std::size_t i = 0; i < kept.size() && i < passes_.size(); ++i) {
    passes_[i] = kept[i];
  }
  if (kept.size() < passes_.size() && passes_[kept.size()].where.node == from) {
    Pass & pass = passes_[kept.size()];
    pass.slots_owner = turned_off.slots_owner;
    pass.slots_stamp_s = turned_off.slots_stamp_s;
    pass.order_owner = turned_off.order_owner;
    pass.last_order_seq = turned_off.last_order_seq;
    pass.min_order_seq = std::max(turned_off.min_order_seq, old_round);
  }
  block_.reset();
  next_block_test_s_ = -1e300;  // the grid is tested along the new route at once
  s_goal_ = goal_s();
  // The lanes up to `from` are the same: the car stands where it stood on both.
  const auto q = setup_.corridor().project(car_.position(), cs_ - kProgressBackM, cs_ + kProgressAheadM);
  cs_ = std::max(cs_, q.s_m);
  lateral_m_ = q.lateral_m;
  s_ = std::max(s_, itinerary_.project(body_centre(), s_ - kProgressBackM, s_ + kProgressAheadM));
  split_blocked_until_cs_ = -1e300;
  // The plan is for the old turn: never kept for a failed first plan on the new route.
  plan_.success = false;
  next_plan_s_ = now_s;
  ++route_seq_;
  ++counters_.replans;
}

bool Onboard::try_dodge(double now_s, const std::optional<Leader> & lead, bool check_window)
{
  const SensorLayerParams & p = sdl_->params();
  next_escape_s_ = now_s + p.retry_s;
  // The escape must end in the lane before the next stop line that holds and behind the car
  // ahead: the SDL may not carry the car into a crossroad or onto another car.
  const double goal_cs = block_->end_cs_m + p.goal_clear_m;
  double limit_cs = setup_.corridor().length_m();
  if (const Pass * open = next_open_pass()) {
    limit_cs = std::min(limit_cs, rear_cs_for_front(stop_point_s(open->where)) - 1.0);
  }
  if (lead) {
    limit_cs = std::min(limit_cs, rear_cs_for_front(lead->rear_s - params_.min_gap_m));
  }
  const double stretch =
    std::min(p.goal_stretch_m, limit_cs - goal_cs - p.escape.goal_position_tolerance_m);
  if (stretch < 0.0 || (check_window && !dodge_window_clear(p.oncoming_clear_m))) {
    ++counters_.dodges_deferred;
    return false;
  }
  escape::EscapeResult r = sdl_->plan_escape(car_, setup_.corridor(), cs_, goal_cs, stretch);
  if (!r.success || r.trajectory.size() < 2) {
    ++counters_.escape_failures;
    return false;
  }
  // The window must hold for the whole escape: a car coming the other way at top speed covers
  // its duration times that speed on top of the margin.
  if (check_window &&
      !dodge_window_clear(p.oncoming_clear_m + r.trajectory.back().t_s * trip_.v_max_mps)) {
    ++counters_.dodges_deferred;
    return false;
  }
  install_plan(std::move(r.trajectory), now_s, true, false);
  dodging_ = true;
  ++counters_.dodges;
  return true;
}

void Onboard::sensor_layer_step(double now_s, const std::optional<Leader> & lead)
{
  // The grid changes only when a scan goes in: the blocked tests (the step's largest SDL cost,
  // ~130 footprint queries) run then, and at least once per scan period (the window ahead
  // moves with the car), and at once after a hand-back or a new route.
  const bool scanned = sdl_->sense(car_, now_s);
  const bool retest = scanned || now_s >= next_block_test_s_;
  if (retest) {
    next_block_test_s_ = now_s + 1.0 / sdl_->params().sensor.rate_hz;
  }
  if (dodging_) {
    // The escape is followed by distance along its path (the speed laws may slow the car).
    const auto & tr = plan_.trajectory;
    const auto & dist = plan_.distance_m;
    const bool driven = plan_.travelled_m >= dist.back() - 0.1;
    if (driven && !dodge_stalled_) {
      // Hand back: the interrupted layer (MDL / CDL) plans on from where the escape ended.
      dodging_ = false;
      block_.reset();
      next_block_test_s_ = -1e300;
      ++counters_.dodges_completed;
      next_plan_s_ = now_s;
      return;
    }
    const auto next = std::upper_bound(dist.begin(), dist.end(), plan_.travelled_m);
    const auto from = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (next - dist.begin()) - 1));
    if (!dodge_stalled_ && (!scanned || !sdl_->blocked(tr, from, sdl_->params().abort_margin_m))) {
      return;
    }
    if (!dodge_stalled_) {
      ++counters_.dodges_aborted;
      dodge_stalled_ = true;
      next_escape_s_ = now_s;
    }
    // Mid-escape, what the sensor has seen since makes the rest of the escape a collision. The
    // MDL may not take over (the lane centre is where the obstacle is): a new escape from
    // here, else the car brakes on the old one's path and tries again every retry_s.
    if (now_s < next_escape_s_) {
      return;
    }
    const double reach = kinematics::braking_distance(v_, params_.a_max_mps2) + kBlockWatchM;
    block_ = sdl_->blockage(setup_.corridor(), std::max(0.0, cs_ - kBlockBehindM), cs_ + reach);
    if (!block_) {
      dodging_ = false;  // nothing blocks any more: back to the interrupted layer
      dodge_stalled_ = false;
      next_plan_s_ = now_s;
      return;
    }
    // Already in the opposite lane: waiting for it to clear would wait for the cars that
    // stopped for us (they see STATE_DODGE in their lane). The new escape leads out of it.
    if (!block_->open_ended && try_dodge(now_s, lead, false)) {
      dodge_stalled_ = false;
    }
    next_escape_s_ = now_s + sdl_->params().retry_s;
    return;
  }
  if (retest) {
    const double brake_m = kinematics::braking_distance(v_, params_.a_max_mps2);
    const bool had_block = block_.has_value();
    block_ = sdl_->blockage(setup_.corridor(), cs_, cs_ + brake_m + kBlockWatchM);
    if (!block_) {
      return;
    }
    // A lane no dodge gets past, ahead of a crossroad we may still turn elsewhere at: the
    // route layer takes another way (SDL -> MDL), and the grid is tested along the new route.
    if (const auto lane = closed_route_lane(*block_)) {
      ++counters_.blockages;
      reroute_around(*lane, now_s);
      return;
    }
    if (!had_block) {
      ++counters_.blockages;
      if (block_->open_ended) {
        ++counters_.lane_blocked;
      }
    }
  }
  if (!block_) {
    return;
  }
  if (!block_->open_ended && block_->begin_cs_m - cs_ <= sdl_->params().dodge_range_m &&
      now_s >= next_escape_s_) {
    try_dodge(now_s, lead, true);
  }
}

void Onboard::drive(double now_s, double dt_s, double v_target)
{
  const double a_law = std::clamp((v_target - v_) / dt_s, -params_.a_max_mps2, params_.a_max_mps2);
  const auto & tr = plan_.trajectory;
  double a = a_law;
  const double tau = now_s - plan_.t0_s;
  // Holding a slot (not early for it: then the fixed-t_g plan times the car) or committed to
  // a crossroad, the car drives at the laws' pace: the slot was sized, and the commitment
  // checked, for the fastest approach and crossing the laws allow.
  const Pass * pass = next_pass();
  // Not while dodging: the escape's speed profile is what its path was checked with.
  const bool max_effort =
    !dodging_ && pass && ((pass->committed && front() > pass->where.entry_s_m - kMaxEffortBeforeEntryM) ||
             (pass->slot && !pass->committed && !(plan_.fixed && plan_.success)));
  if (!max_effort && !tr.empty() && tau < tr.back().t_s) {
    // The plan's acceleration at this time, never above the laws'. A failed plan (the best
    // trajectory Tiji found) may not leave a standing car stuck: it still creeps.
    auto it = std::upper_bound(tr.begin(), tr.end(), tau + 1e-9,
                               [](double t, const kinematics::TrajectorySample & x) { return t < x.t_s; });
    const auto k = static_cast<std::size_t>(std::max<std::ptrdiff_t>(0, (it - tr.begin()) - 1));
    double a_plan = tr[k].control.a_mps2;
    if (!plan_.success && v_ < kCreepMps) {
      a_plan = std::max(a_plan, kCreepAccelMps2);
    }
    a = std::min(a, a_plan);
  }
  kinematics::Control u = kinematics::admissible_control(car_, {a, 0.0}, dt_s, car_params_);
  const double travelled = plan_.travelled_m + (v_ + 0.5 * u.a_mps2 * dt_s) * dt_s;
  double zeta = 0.0;
  if (!tr.empty()) {
    // Steering: the plan's phi where the car will be at the end of the step, along the plan.
    const auto & d = plan_.distance_m;
    const auto it = std::lower_bound(d.begin(), d.end(), travelled);
    double phi = tr.back().state.phi_rad;
    if (it == d.begin()) {
      phi = tr.front().state.phi_rad;
    } else if (it != d.end()) {
      const auto k = static_cast<std::size_t>(it - d.begin());
      const double span = d[k] - d[k - 1];
      const double t = span > 1e-9 ? (travelled - d[k - 1]) / span : 1.0;
      phi = (1.0 - t) * tr[k - 1].state.phi_rad + t * tr[k].state.phi_rad;
    }
    zeta = (phi - car_.phi_rad) / dt_s;
  }
  u = kinematics::admissible_control(car_, {u.a_mps2, zeta}, dt_s, car_params_);
  car_ = kinematics::step_rk4(car_, u, dt_s, car_params_);
  // A control re-derived to land v exactly on a bound can miss it by round-off (1e-18).
  car_.v_mps = std::clamp(car_.v_mps, 0.0, car_params_.v_max_mps);
  control_ = u;
  plan_.travelled_m = travelled;
  a_ = u.a_mps2;
  v_ = car_.v_mps;
  // Progress: the rear axle along the corridor, the body centre along the itinerary.
  const tiji::Corridor & corridor = setup_.corridor();
  // Off the lane (a bend tighter than the car can turn), the nearest part of the corridor
  // may lie further on: search further, so that the goal moves on and the car rejoins.
  const double ahead = std::abs(lateral_m_) > kOffLaneM ? kRejoinAheadM : kProgressAheadM;
  const auto q = corridor.project(car_.position(), cs_ - kProgressBackM, cs_ + ahead);
  cs_ = std::max(cs_, q.s_m);
  lateral_m_ = q.lateral_m;
  counters_.lateral_max_m = std::max(counters_.lateral_max_m, std::abs(q.lateral_m));
  const core::Vec2 c = body_centre();
  const double s_c = itinerary_.project(c, s_ - kProgressBackM, s_ + kProgressAheadM);
  counters_.itinerary_offset_max_m =
    std::max(counters_.itinerary_offset_max_m, (itinerary_.position(s_c) - c).norm());
  // Where the corridor rounds or loops away from the polygon (U-turn loops, bends tighter
  // than the car turns), the polygon projection stalls: the corridor progress carries on.
  const double centre_ahead = 0.5 * params_.length_m - params_.rear_axle_offset_m;
  s_ = std::max({s_, s_c, itinerary_s_of(cs_ + centre_ahead)});
}

void Onboard::step(double now_s, double dt_s)
{
  if (ended_) {
    return;
  }
  picture_.forget_stale(now_s, kForgetAfterS, [&](std::uint32_t id, const traffic::KnownVehicle & v) {
    const bool keep = v.state->v_mps < kStandingStillMps &&
                      now_s - v.received_s <= kForgetHeardStandingAfterS &&
                      ownership_.heard_by_an_owner(id, now_s);
    if (keep && kept_silent_[id] != v.received_s) {
      kept_silent_[id] = v.received_s;
      ++counters_.silent_cars_kept;
    }
    return keep;
  });
  for (auto * records : {&standing_since_, &appeared_s_, &kept_silent_}) {
    for (auto it = records->begin(); it != records->end();) {
      it = picture_.find(it->first) ? std::next(it) : records->erase(it);
    }
  }
  for (auto it = set_off_.begin(); it != set_off_.end();) {
    it = now_s - it->second.until_s > kStandoffSetOffS ? set_off_.erase(it) : std::next(it);
  }
  if (!departed_) {
    if (now_s < trip_.depart_s || hold_departure_ || !spawn_clear(now_s) ||
        !start_clear_of_lane_exits(now_s)) {
      return;
    }
    departed_ = true;
    departure_s_ = now_s;
  }

  last_step_s_ = now_s;
  if (v_ < kStandingStillMps) {
    waiting_since_s_ = waiting_since_s_.value_or(now_s);
  } else {
    waiting_since_s_.reset();
  }
  const double front_before = front();
  const auto lead = leader(now_s);
  if (lead && lead->id != last_leader_id_) {
    const double gap = lead->rear_s - front();
    const double stop = kinematics::braking_distance(v_, params_.a_max_mps2) + params_.min_gap_m;
    if (gap < stop) {
      ++counters_.leaders_found_late;
      const auto it = appeared_s_.find(lead->id);
      late_leader_ = LateLeader{lead->id, now_s, gap, stop, v_,
                                it == appeared_s_.end() ? 0.0 : now_s - it->second};
    }
  }
  last_leader_id_ = lead ? lead->id : wire::kNone;
  if (sdl_) {
    sensor_layer_step(now_s, lead);
  }
  double v_target = speed_law(now_s, dt_s, lead);
  if (block_ && !dodging_) {
    // SDL > CDL > MDL: whatever the other layers allow, the car stops before what its grid
    // says blocks the lane, until an escape around it starts.
    const double front_cs = block_->begin_cs_m - sdl_->params().standoff_m + params_.length_m -
                            params_.rear_axle_offset_m;
    const double stop_s = itinerary_s_of(front_cs - 0.5 * params_.length_m) +
                          0.5 * params_.length_m - kBlockStopMarginM;
    v_target = std::min(v_target, std::max(0.0, stop_law(stop_s, dt_s)));
  }
  if (dodge_stalled_) {
    v_target = std::min(v_target, std::max(0.0, stop_law(front(), dt_s)));
  }
  // A car the laws hold at a standstill needs no plan; it plans as soon as it may move. An
  // escape being driven is the plan until it ends.
  const bool held = v_ < kStandstillMps && v_target < kStandstillMps;
  if (!held && !dodging_ && now_s >= next_plan_s_ - 1e-9) {
    replan(now_s, v_target);
    next_plan_s_ = now_s + params_.replan_period_s;
  }
  drive(now_s, dt_s, v_target);
  if (v_ < kStandstillMps) {
    counters_.stopped_time_s += dt_s;
  }
  for (auto & p : passes_) {
    if (!p.done && !p.committed && front() > p.where.entry_s_m) {
      // Only reachable through a stop law overrun (or a trip that starts in the region);
      // recorded so the region is released.
      p.committed = true;
      counters_.stop_lines_run += front_before <= p.where.entry_s_m ? 1 : 0;
    }
    if (!p.done && p.committed && rear() > p.where.exit_s_m) {
      p.done = true;
      release(p, now_s + dt_s);
      if (p.coordinated && p.conflict) {
        const double d = now_s + dt_s - p.order_s;
        ++counters_.crossroad_coordinations;
        counters_.coordination_time_s += d;
        counters_.coordination_max_s = std::max(counters_.coordination_max_s, d);
      }
    }
  }
  if (s_ >= s_goal_) {
    ended_ = true;
    arrival_s_ = now_s + dt_s;
    platooning_.end(arrival_s_);
  }
  counters_.platoon_coordinations = platooning_.joins();
  counters_.platoon_merges = platooning_.merges();
  counters_.platoon_time_s = platooning_.time_following_s(now_s + dt_s);
}

void Onboard::brake_blind(double now_s, double dt_s)
{
  if (!departed_ || ended_) {
    return;
  }
  drive(now_s, dt_s, 0.0);
  if (v_ < kStandstillMps) {
    counters_.stopped_time_s += dt_s;
  }
}

void Onboard::on_ownership(const wire::CrossroadOwnership & heartbeat)
{
  if (ownership_.update(heartbeat) == traffic::OwnershipTable::Heard::Foreign) {
    ++counters_.heartbeats_rejected;
  }
}

std::optional<Onboard::Unheard> Onboard::unheard_by_owner(double now_s)
{
  // Far enough out that a car renewing its writers is heard, and ordered, before it has to
  // stop: the owner hears every tile within 150 m of its crossroads.
  constexpr double kHearingCheckM = 80.0;
  const Pass * pass = departed_ && !ended_ && !trip_.dynamic_obstacle ? next_open_pass() : nullptr;
  if (pass == nullptr || room_to(pass->where.stop_s_m) >= kHearingCheckM) {
    unheard_.reset();
    return std::nullopt;
  }
  const auto owner = ownership_.owner_of(pass->where.node, now_s);
  // Unowned counts if no heartbeat ever claimed the crossroad, or if its last claim lapsed
  // kLostClaimLeases leases ago. A claim lapsed for a lease or two is an owner that stalled (on
  // a starved machine, all the time) or died and is being taken over by a standby; lapsed that
  // long, the car has lost the owner: its reader lost the owner's writer, or the two
  // participants lost each other (N = 150, sessions 33-34: cars stood at their stop lines for
  // the rest of the run). A car that rejoined keeps the claims it knew, so that one only shows
  // as lapsed.
  constexpr double kLostClaimLeases = 5.0;
  const auto claim = ownership_.claim_on(pass->where.node);
  const bool unowned =
    !owner && (!claim || now_s - claim->expires_s >= kLostClaimLeases * (claim->expires_s - claim->stamp_s));
  if (owner ? ownership_.hears(*owner, id()) != false : !unowned) {
    unheard_.reset();  // heard (or the owner lists nobody: nothing to tell), or a claim lapsed lately
    return std::nullopt;
  }
  const std::uint32_t who = owner ? *owner : wire::kNone;
  if (!unheard_ || unheard_->owner != who || unheard_->crossroad != pass->where.node) {
    unheard_ = Unheard{who, pass->where.node, now_s, 0.0};
  }
  // A car standing at its stop line (room_to a hair below 0) is logged 0 m before it, not -0 m.
  unheard_->to_stop_m = std::max(0.0, room_to(pass->where.stop_s_m));
  return unheard_;
}

void Onboard::on_platoon(const wire::PlatoonMessage & msg, double now_s)
{
  platooning_.on_message(msg, now_s);
}

CarAhead Onboard::car_ahead(const Leader & lead) const
{
  CarAhead ahead;
  ahead.id = lead.id;
  ahead.gap_m = lead.rear_s - front();
  const traffic::KnownVehicle * known = picture_.find(lead.id);
  ahead.agent = known && !known->dynamic_obstacle();
  ahead.platoon_id = known && known->state ? known->state->platoon_id : wire::kNone;
  // Same path: the lane it is on is ours now or next, and its next lane is the one we take
  // after that (or we end on that lane).
  ahead.same_next_lane = false;
  if (known && known->state && known->route) {
    const auto & mine = itinerary_.lanes();
    const auto & theirs = known->route->edges;
    const std::uint32_t their_index = known->state->route_index;
    std::size_t i = 0;
    while (i + 1 < mine.size() && s_ > mine[i].end_s_m) {
      ++i;
    }
    for (std::size_t j = i; j < std::min(i + 2, mine.size()); ++j) {
      if (mine[j].tg_edge == known->state->tg_edge) {
        const std::uint32_t my_after = j + 1 < mine.size() ? mine[j + 1].tg_edge : wire::kNone;
        const std::uint32_t their_after =
          their_index + 1 < theirs.size() ? theirs[their_index + 1] : wire::kNone;
        ahead.same_next_lane = my_after == wire::kNone || my_after == their_after;
        break;
      }
    }
  }
  return ahead;
}

double Onboard::platoon_speed(const Leader & lead) const
{
  const traffic::KnownVehicle * known = picture_.find(lead.id);
  if (!known || !known->state) {
    return 0.0;
  }
  const auto & st = *known->state;
  // Turn rates from the steering angles (the leader's wheelbase taken as ours).
  const double inv_l = 1.0 / car_params_.wheelbase_m;
  platoon::Motion leader{st.x_m, st.y_m, st.theta_rad, st.v_mps,
                         st.v_mps * std::tan(st.phi_rad) * inv_l};
  platoon::Motion me{car_.x_m, car_.y_m, car_.theta_rad, v_,
                     v_ * std::tan(car_.phi_rad) * inv_l};
  // Desired bumper gap: the car-following law's own equilibrium spacing plus 1 m, so that the
  // platoon law tracks it smoothly and the car-following bound stays a backstop.
  const double a = params_.a_max_mps2;
  const double gap = params_.min_gap_m + params_.headway_s * v_ +
                     kinematics::braking_distance(v_, a) * (1.0 / params_.plan_brake_fraction - 1.0) + 1.0;
  platoon::Formation desired;
  desired.l_m = 0.5 * st.length_m + gap + params_.length_m - params_.rear_axle_offset_m -
                params_.platoon_d_m;
  platoon::Gains gains;
  gains.k_l = params_.platoon_k_l;
  gains.d_m = params_.platoon_d_m;
  const platoon::Command cmd = platoon::l_psi_control(leader, me, desired, gains);
  return std::clamp(cmd.v_mps, 0.0, trip_.v_max_mps);
}

wire::VehicleState Onboard::state_message(double now_s)
{
  wire::VehicleState st;
  st.vehicle_id = trip_.vehicle_id;
  st.seq = ++seq_;
  st.stamp_s = now_s;
  st.kind = trip_.dynamic_obstacle ? wire::VehicleKind::KIND_DYNAMIC_OBSTACLE
                                   : wire::VehicleKind::KIND_AGENT;
  st.state = wire::LayerState::STATE_FREE;
  st.crossroad_id = wire::kNone;
  if (platooning_.following()) {
    st.state = wire::LayerState::STATE_COORDINATION_PLATOONING;
  }
  for (const auto & p : passes_) {
    if (!p.done && p.coordinated) {
      st.state = wire::LayerState::STATE_COORDINATION_CROSSING;  // the crossroad decides first
    }
    if (!p.done && p.slot) {
      st.crossroad_id = p.where.node;
      break;
    }
  }
  if (dodging_) {
    st.state = wire::LayerState::STATE_DODGE;  // the SDL overrides the other layers
  }
  if (ended_) {
    st.state = wire::LayerState::STATE_END;
  }
  const core::Vec2 p = body_centre();
  st.x_m = p.x();
  st.y_m = p.y();
  st.theta_rad = core::wrap_angle(car_.theta_rad);
  st.phi_rad = car_.phi_rad;
  st.v_mps = v_;
  st.a_mps2 = a_;
  st.tg_edge = wire::kNone;
  st.route_index = 0;
  const auto & lanes = itinerary_.lanes();
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    if (s_ >= lanes[i].begin_s_m && s_ <= lanes[i].end_s_m) {
      st.tg_edge = lanes[i].tg_edge;
      st.route_index = static_cast<std::uint32_t>(i);
    }
  }
  st.s_m = s_;
  st.itinerary_length_m = itinerary_.length_m();
  st.route_seq = route_seq_;
  st.platoon_id = platooning_.platoon_id();
  st.leader_id = platooning_.leader_id();
  st.length_m = params_.length_m;
  st.width_m = params_.width_m;
  return st;
}

wire::RouteAnnouncement Onboard::route_message(double now_s) const
{
  wire::RouteAnnouncement r;
  r.vehicle_id = trip_.vehicle_id;
  r.route_seq = route_seq_;
  r.stamp_s = now_s;
  r.kind = trip_.dynamic_obstacle ? wire::VehicleKind::KIND_DYNAMIC_OBSTACLE
                                  : wire::VehicleKind::KIND_AGENT;
  r.start_node = trip_.route.nodes.front();
  r.goal_node = trip_.route.nodes.back();
  r.nodes = trip_.route.nodes;
  r.edges = trip_.route.edges;
  for (const auto & p : passes_) {
    r.stretches.push_back({p.where.node, p.where.in_edge, p.where.out_edge, p.where.entry_s_m,
                           p.where.exit_s_m, p.v_limit_mps});
  }
  r.length_m = itinerary_.length_m();
  r.v_max_mps = trip_.v_max_mps;
  r.a_max_mps2 = params_.a_max_mps2;
  r.vehicle_length_m = params_.length_m;
  // Model of the future: the free-flow profile from departure (accelerate, cruise).
  const double dist = s_goal_ - s_start_;
  for (int i = 0; i <= 8; ++i) {
    const double d = dist * i / 8.0;
    const auto t = priority::fastest_travel(d, 0.0, trip_.v_max_mps, params_.a_max_mps2);
    r.speed_profile.push_back({trip_.depart_s + t.time_s, s_start_ + d, t.end_speed_mps});
  }
  return r;
}

std::vector<wire::Release> Onboard::take_releases()
{
  std::vector<wire::Release> out;
  out.swap(releases_);
  return out;
}

}  // namespace coopnav::vehicle
