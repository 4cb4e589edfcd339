// The promise of the geometric stop lines (map::compute_crossroad_limits) checked against what
// a car really drives: the corridor of its itinerary (vehicle_corridor: corners rounded, up to
// StopLineParams::corner_offset_m inside a crossroad turn's corner), not the itinerary's
// polygon. A car standing at or behind its stop line, on its own corridor, is
// clear of every car crossing from another in-lane between that one's stop line and its
// clearing point; a car whose rear is at or past a clearing point is clear of every car
// leaving on another out-lane. On Krems a car standing at its stop line was touched by a car
// turning right whose corridor cut the corner by 1 m (N = 100, seed 2, crossroad 16).
//
// Each path is an itinerary of its two lanes, with the straightest lane before and after them
// where those end at crossroads (the corridor near a crossroad depends on the ones next to it;
// other trips through those may round their corners differently); the cars crossing also take
// the paths through two crossroads joined by a lane shorter than 10 m (the owners decide such a
// pass as one, and a trip's corridor turns over both corners at once). Capped stop lines and
// clearing points promise to clear the turns only and are skipped, and so are U-turns and turn loops
// (StopLineParams::driven_lines: trips take neither).
//
// The turn-round setbacks of dead ends (LaneCrossroadLimits::turn_round_setback_m) the same
// way: a car whose trip ends there never touches one turning round in the dead end.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "coopnav/core/angles.hpp"
#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/vehicle/onboard.hpp"
#include "shared_maps.hpp"

namespace coopnav::vehicle::test
{
namespace
{

using coopnav::testing::shared_map;

// Sampling of the corridors [m]; body positions this far behind a stop line (or past a
// clearing point) are tested too: the promise holds for every place a queue may stand.
constexpr double kStepM = 0.1;
constexpr double kQueueM = 3.0;

struct Pose
{
  core::Vec2 centre;
  double heading;
  double s;  // itinerary arc length of the body centre
};

struct DrivenPath
{
  std::uint32_t in;
  std::uint32_t out;
  double stop_s;   // front bumper limit on the itinerary
  double clear_s;  // rear bumper limit
  bool stop_capped;
  bool clear_capped;
  std::vector<Pose> poses;
  std::uint32_t via{map::kInvalidId};  // the short lane of a path through a cluster
};

core::Vec2 end_direction(const map::CityMap & city, std::uint32_t lane, bool at_end)
{
  const auto & ids = city.tg().edge(lane).gg_nodes;
  const core::Vec2 a = city.gg().node(at_end ? ids[ids.size() - 2] : ids[0]).position;
  const core::Vec2 b = city.gg().node(at_end ? ids.back() : ids[1]).position;
  return (b - a).normalized();
}

// The straightest lane a trip takes before `lane` (before = true) or after it, if its far
// end is a crossroad: the corridor near a crossroad depends on the ones next to it.
std::optional<std::uint32_t> straight_on(const map::CityMap & city, std::uint32_t lane, bool before)
{
  const auto & tg = city.tg();
  const std::uint32_t node = before ? tg.edge(lane).from : tg.edge(lane).to;
  if (!tg.node(node).is_crossroad()) {
    return std::nullopt;
  }
  std::optional<std::uint32_t> best;
  double best_dot = -2.0;
  const core::Vec2 here = end_direction(city, lane, !before);
  for (const std::uint32_t e : before ? tg.node(node).in_edges : tg.node(node).out_edges) {
    if (!(before ? map::is_regular_turn(city.gg(), tg, e, lane) : map::is_regular_turn(city.gg(), tg, lane, e))) {
      continue;
    }
    const double dot = end_direction(city, e, before).dot(here);
    if (dot > best_dot) {
      best_dot = dot;
      best = e;
    }
  }
  return best;
}

map::Route route_of(const map::CityMap & city, std::vector<std::uint32_t> edges)
{
  map::Route route;
  route.edges = std::move(edges);
  route.nodes = {city.tg().edge(route.edges.front()).from};
  for (const std::uint32_t e : route.edges) {
    route.nodes.push_back(city.tg().edge(e).to);
  }
  return route;
}

// Poses of the corridor a car drives along `it` whose itinerary arc length is in [lo, hi].
std::vector<Pose> corridor_poses(const map::CityMap & city, const map::Itinerary & it, double lo, double hi)
{
  const tiji::Corridor corridor = vehicle_corridor(it, city.stop_line_params());
  std::vector<Pose> poses;
  double s_prev = 0.0;
  for (double cs = 0.0; cs <= corridor.length_m(); cs += kStepM) {
    const core::Vec2 c = corridor.position(cs);
    const double s = it.project(c, s_prev - 2.0, s_prev + 10.0);
    s_prev = s;
    if (s >= lo && s <= hi) {
      poses.push_back({c, corridor.heading_rad(cs), s});
    }
  }
  return poses;
}

std::vector<DrivenPath> driven_paths(const map::CityMap & city, std::uint32_t v)
{
  const auto & tg = city.tg();
  std::vector<DrivenPath> out;
  for (const std::uint32_t in : tg.node(v).in_edges) {
    for (const std::uint32_t o : tg.node(v).out_edges) {
      if (!map::is_regular_turn(city.gg(), tg, in, o)) {
        continue;
      }
      map::Route route;
      route.edges = {in, o};
      if (const auto pred = straight_on(city, in, true)) {
        route.edges.insert(route.edges.begin(), *pred);
      }
      if (const auto succ = straight_on(city, o, false)) {
        route.edges.push_back(*succ);
      }
      route.nodes = {tg.edge(route.edges.front()).from};
      for (const std::uint32_t e : route.edges) {
        route.nodes.push_back(tg.edge(e).to);
      }
      const map::Itinerary it(city, route);
      const auto pass = std::find_if(it.crossroads().begin(), it.crossroads().end(),
                                     [&](const auto & c) { return c.node == v && c.in_edge == in; });
      if (pass == it.crossroads().end()) {
        continue;
      }
      // Only around this crossroad: what a stop line or clearing point can reach.
      out.push_back({in, o, pass->stop_s_m, pass->clear_s_m, city.crossroad_limits(in).stop_capped,
                     city.crossroad_limits(o).clear_capped,
                     corridor_poses(city, it, pass->stop_s_m - 30.0, pass->clear_s_m + 30.0)});
    }
  }
  return out;
}

// The paths through two crossroads joined by a lane shorter than
// scenario::kJointOwnershipLaneM that pass v (in-lane, short lane, out-lane: the owners decide
// the pass of both as one, and the corridor turns over both corners at once), with the stop
// line at the first crossroad and the clearing point at the second.
std::vector<DrivenPath> paths_through_clusters(const map::CityMap & city, std::uint32_t v)
{
  const auto & tg = city.tg();
  std::vector<DrivenPath> out;
  for (std::uint32_t m = 0; m < tg.num_edges(); ++m) {
    const auto & em = tg.edge(m);
    if (em.lane_length_m >= scenario::kJointOwnershipLaneM || (em.from != v && em.to != v) ||
        !tg.node(em.from).is_crossroad() || !tg.node(em.to).is_crossroad()) {
      continue;
    }
    for (const std::uint32_t in : tg.node(em.from).in_edges) {
      for (const std::uint32_t o : tg.node(em.to).out_edges) {
        const bool back = tg.is_u_turn(in, o);
        if (!map::is_regular_turn(city.gg(), tg, in, m) || !map::is_regular_turn(city.gg(), tg, m, o) || back) {
          continue;
        }
        std::vector<std::uint32_t> edges{in, m, o};
        if (const auto pred = straight_on(city, in, true)) {
          edges.insert(edges.begin(), *pred);
        }
        if (const auto succ = straight_on(city, o, false)) {
          edges.push_back(*succ);
        }
        const map::Itinerary it(city, route_of(city, edges));
        const auto & passes = it.crossroads();
        const auto first = std::find_if(passes.begin(), passes.end(),
                                        [&](const auto & c) { return c.node == em.from && c.in_edge == in; });
        const auto second = std::find_if(passes.begin(), passes.end(),
                                         [&](const auto & c) { return c.node == em.to && c.out_edge == o; });
        if (first == passes.end() || second == passes.end()) {
          continue;
        }
        out.push_back({in, o, first->stop_s_m, second->clear_s_m, city.crossroad_limits(in).stop_capped,
                       city.crossroad_limits(o).clear_capped,
                       corridor_poses(city, it, first->stop_s_m - 30.0, second->clear_s_m + 30.0), m});
      }
    }
  }
  return out;
}

kinematics::PlacedFootprint body(const Pose & q, const kinematics::CarParams & car)
{
  // The reference point at the body centre (the state's x, y are the centre on the wire).
  return {{car.length_m, car.width_m, 0.5 * car.length_m}, q.centre.x(), q.centre.y(), q.heading};
}

struct Violation
{
  std::uint32_t node;
  std::uint32_t standing_in;
  std::uint32_t standing_out;
  std::uint32_t moving_in;
  std::uint32_t moving_out;
  bool at_stop_line;
  double depth_m;  // overlap still there with both bodies shrunk by this much (a lower bound)
};

// Every (standing, moving) pair of paths of crossroad v that breaks the promise.
void check_crossroad(const map::CityMap & city, std::uint32_t v, const kinematics::CarParams & car,
                     std::vector<Violation> & violations, std::size_t & checked)
{
  const std::vector<DrivenPath> paths = driven_paths(city, v);
  std::vector<DrivenPath> moving = paths;
  for (DrivenPath & through : paths_through_clusters(city, v)) {
    moving.push_back(std::move(through));
  }
  const double half = 0.5 * car.length_m;
  const double reach = car.length_m + car.width_m;
  for (const DrivenPath & st : paths) {
    for (const bool at_stop : {true, false}) {
      if (at_stop ? st.stop_capped : st.clear_capped) {
        continue;
      }
      const double lo = at_stop ? st.stop_s - half - kQueueM : st.clear_s + half;
      const double hi = at_stop ? st.stop_s - half : st.clear_s + half + kQueueM;
      for (const DrivenPath & mv : at_stop ? moving : paths) {
        // (A car on a cluster's short lane is one passing both crossroads; the clearing points
        // are solved for each crossroad's own paths.)
        if ((at_stop ? mv.in == st.in : mv.out == st.out) || st.in == mv.via || st.out == mv.via) {
          continue;
        }
        ++checked;
        bool hit = false;
        double depth = 0.0;
        for (const Pose & a : st.poses) {
          if (a.s < lo || a.s > hi) {
            continue;
          }
          for (const Pose & b : mv.poses) {
            if (b.s < mv.stop_s - half || b.s > mv.clear_s + half ||
                (a.centre - b.centre).norm() > reach) {
              continue;
            }
            if (kinematics::footprints_overlap(body(a, car), body(b, car))) {
              hit = true;
              for (const double shrink : {0.02, 0.05, 0.1, 0.2, 0.5}) {
                if (kinematics::footprints_overlap(body(a, car), body(b, car), -shrink)) {
                  depth = std::max(depth, shrink);
                }
              }
            }
          }
        }
        if (hit) {
          violations.push_back({v, st.in, st.out, mv.in, mv.out, at_stop, depth});
        }
      }
    }
  }
}

// Where every lane of both paths is at least this long [m] (scenario::kJointOwnershipLaneM):
// shorter ones join close crossroads, whose owner decides a car's pass of both as one
// (CrossroadOwner::joined_from), and there a real trip's corridor turns over both corners at
// once, which the itinerary of two lanes does not show.
constexpr double kLongLaneM = 10.0;
// Deeper than this is a broken promise, not the sampling of the lines [m].
constexpr double kToleranceM = 0.1;

bool all_long(const map::CityMap & city, const Violation & x)
{
  const auto & tg = city.tg();
  for (const std::uint32_t e : {x.standing_in, x.standing_out, x.moving_in, x.moving_out}) {
    if (tg.edge(e).lane_length_m < kLongLaneM) {
      return false;
    }
  }
  return true;
}

// The violations that count: on long lanes, deeper than the tolerance.
std::size_t broken(const map::CityMap & city, const std::vector<Violation> & violations)
{
  return static_cast<std::size_t>(std::count_if(
    violations.begin(), violations.end(),
    [&](const Violation & x) { return all_long(city, x) && x.depth_m >= kToleranceM; }));
}

std::vector<Violation> check_city(const map::CityMap & city, const char * name)
{
  const kinematics::CarParams car;
  std::vector<Violation> violations;
  std::size_t checked = 0;
  for (std::uint32_t v = 0; v < city.tg().num_nodes(); ++v) {
    if (city.tg().node(v).is_crossroad()) {
      check_crossroad(city, v, car, violations, checked);
    }
  }
  std::printf("%s: %zu (standing path, crossing path) pairs, %zu where the bodies touch, %zu of "
              "them on lanes >= %.0f m all, %zu of those by %.2f m or more\n",
              name, checked, violations.size(),
              static_cast<std::size_t>(std::count_if(
                violations.begin(), violations.end(),
                [&](const Violation & x) { return all_long(city, x); })),
              kLongLaneM, broken(city, violations), kToleranceM);
  // Every one on long lanes, then a few of the others.
  std::vector<Violation> shown;
  std::copy_if(violations.begin(), violations.end(), std::back_inserter(shown),
               [&](const Violation & x) { return all_long(city, x); });
  for (std::size_t i = 0, others = 0; i < violations.size() && others < 8; ++i) {
    if (!all_long(city, violations[i])) {
      shown.push_back(violations[i]);
      ++others;
    }
  }
  for (const Violation & x : shown) {
    const auto & tg = city.tg();
    std::printf("  crossroad %u: standing %u->%u at its %s, crossing %u->%u (lanes %.1f %.1f / %.1f %.1f m), depth >= %.2f m\n", x.node,
                x.standing_in, x.standing_out, x.at_stop_line ? "stop line" : "clearing point",
                x.moving_in, x.moving_out, tg.edge(x.standing_in).lane_length_m, tg.edge(x.standing_out).lane_length_m, tg.edge(x.moving_in).lane_length_m, tg.edge(x.moving_out).lane_length_m, x.depth_m);
  }
  return violations;
}


// How a car that follows another tells it for its leader (Onboard::leader: kSameLaneLateralM,
// kSameLaneHeadingRad): a car turning round that is still this close to the follower's line,
// heading along it, is followed, not driven into.
constexpr double kLeaderLateralM = 2.0;
constexpr double kLeaderHeadingRad = 0.9;

struct TurnRoundCheck
{
  std::size_t lanes{0};     ///< dead-end lanes with a lane back, not capped
  std::size_t touched{0};   ///< where a car ending its trip there is touched by the loop
};

// For every dead end: a car whose trip ends on its in-lane drives its own corridor until its
// front is `setback` before the lane end (or the city's turn-round setback), and stands there
// (up to kQueueM further back); a car turning round there drives the corridor of in-lane then
// out-lane. The two must never touch where they can meet: while the one turning round is on
// the other's line heading its way, the other follows it (it is its leader), so only once its
// rear is past the standing car's front can that car be at its goal; once it is off that line
// (its loop, its way out) the other may be anywhere on its way to the goal.
TurnRoundCheck check_turn_rounds(const map::CityMap & city, bool at_setback, const char * name)
{
  const auto & tg = city.tg();
  const kinematics::CarParams car;
  const double half = 0.5 * car.length_m;
  TurnRoundCheck check;
  for (std::uint32_t v = 0; v < tg.num_nodes(); ++v) {
    if (!tg.node(v).is_dead_end()) {
      continue;
    }
    for (const std::uint32_t in : tg.node(v).in_edges) {
      const std::uint32_t back = tg.edge(in).reverse_lane;
      const auto & limits = city.crossroad_limits(in);
      if (back == map::kInvalidId || limits.turn_round_capped) {
        continue;
      }
      std::vector<std::uint32_t> edges{in};
      if (const auto pred = straight_on(city, in, true)) {
        edges.insert(edges.begin(), *pred);
      }
      const map::Itinerary ending_it(city, route_of(city, edges));
      const double front_s =
        ending_it.lanes().back().end_s_m - (at_setback ? limits.turn_round_setback_m : 0.0);
      const std::vector<Pose> ending =
        corridor_poses(city, map::Itinerary(city, route_of(city, edges)), front_s - half - 40.0, front_s - half);
      const std::vector<Pose> its_line =
        corridor_poses(city, map::Itinerary(city, route_of(city, edges)), front_s - half - 40.0, front_s + 80.0);
      edges.push_back(back);
      if (const auto succ = straight_on(city, back, false)) {
        edges.push_back(*succ);
      }
      const std::vector<Pose> turning =
        corridor_poses(city, map::Itinerary(city, route_of(city, edges)), front_s - half - 40.0, front_s + 80.0);
      const auto followed = [&](const Pose & q) {
        return std::any_of(its_line.begin(), its_line.end(), [&](const Pose & r) {
          return (q.centre - r.centre).norm() <= kLeaderLateralM &&
                 std::abs(core::wrap_angle(q.heading - r.heading)) <= kLeaderHeadingRad;
        });
      };
      ++check.lanes;
      bool touched = false;
      for (const Pose & b : turning) {
        if (b.s > ending_it.lanes().back().end_s_m + tg.edge(back).lane_length_m) {
          break;  // past the way out: the next crossroad's traffic
        }
        const bool off_the_line = !followed(b);
        if (!off_the_line && b.s - half <= front_s + OnboardParams{}.min_gap_m) {
          continue;
        }
        for (const Pose & a : ending) {
          if (a.s < ending_it.lanes().back().begin_s_m + half) {
            continue;  // still in the crossroad before the lane: its owner's traffic
          }
          const bool standing = a.s >= front_s - half - kQueueM;
          touched = touched || ((standing || off_the_line) &&
                                (a.centre - b.centre).norm() < car.length_m + car.width_m &&
                                kinematics::footprints_overlap(body(a, car), body(b, car), -kToleranceM));
        }
      }
      if (touched) {
        ++check.touched;
        if (at_setback) {
          std::printf("  dead end %u: a car ending on lane %u (%.1f m) %.2f m before its end is touched by one turning round\n",
                      v, in, tg.edge(in).lane_length_m, limits.turn_round_setback_m);
        }
      }
    }
  }
  std::printf("%s: %zu dead-end lanes with a way back; a car ending its trip %s touched by one turning round on %zu\n",
              name, check.lanes, at_setback ? "at the turn-round setback" : "at the lane end", check.touched);
  return check;
}

TEST(StopLinesDriven, GridCityACarStandingAtATurnRoundSetbackIsClearOfTheLoop)
{
  const map::CityMap city = map::load_city("grid:1x2");
  const TurnRoundCheck at_setback = check_turn_rounds(city, true, "grid:1x2");
  EXPECT_EQ(at_setback.lanes, 2u);
  EXPECT_EQ(at_setback.touched, 0u);
  EXPECT_EQ(check_turn_rounds(city, false, "grid:1x2").touched, 2u);  // the check can fail
}

TEST(StopLinesDriven, KremsACarStandingAtATurnRoundSetbackIsClearOfTheLoop)
{
  const std::string path = shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const map::CityMap city = map::load_city(path);
  const TurnRoundCheck at_setback = check_turn_rounds(city, true, "krems");
  EXPECT_GT(at_setback.lanes, 50u);
  EXPECT_EQ(at_setback.touched, 0u);
  EXPECT_GT(check_turn_rounds(city, false, "krems").touched, at_setback.lanes / 2);
}

TEST(StopLinesDriven, GridCityStandingCarsAreClearOfTheCorridorsOfOtherPaths)
{
  const map::CityMap city = map::make_grid_city(map::GridParams{});
  EXPECT_TRUE(check_city(city, "grid:3x3").empty());

}

TEST(StopLinesDriven, KremsStandingCarsAreClearOfTheCorridorsOfOtherPaths)
{
  const std::string path = shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const map::CityMap city = map::load_city(path);
  EXPECT_EQ(broken(city, check_city(city, "krems")), 0u);
  // The check can fail: the stop lines of the polygon alone (until session 26) break it.
  map::StopLineParams polygon_only;
  polygon_only.driven_lines = false;
  const map::CityMap before = map::load_city(path, polygon_only);
  EXPECT_GT(broken(before, check_city(before, "krems, polygon only")), 100u);
  // ... and so do those of each crossroad of a cluster alone, against the lines through both
  // (until session 28; Krems 149/139, N = 100 seed 4).
  map::StopLineParams each_alone;
  each_alone.cluster_lane_m = 0.0;
  const map::CityMap alone = map::load_city(path, each_alone);
  EXPECT_GT(broken(alone, check_city(alone, "krems, each crossroad of a cluster alone")), 0u);
}

}  // namespace
}  // namespace coopnav::vehicle::test
