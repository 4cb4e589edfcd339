// Scenes of the Krems runs (sessions 26-27), rebuilt with two Onboards that hear each other
// every step, and the crossroad owner:
//  - crossroad 139: a dynamic obstacle turning right from lane 48 onto lane 421 held before the
//    crossroad for good (its lane-exit guard on 421 found an agent standing at its stop line on
//    lane 422, alongside), while that agent gave way to it: a standoff until the run's cut;
//  - dead end 431: an agent turned round in the stub while a dynamic obstacle that followed it
//    in drove into its loop (neither took the other for a car of its lane);
//  - dead end 374: an agent whose trip ends in the dead end drove into the loop of an agent
//    turning round there (it does not loop itself, so it had no lane-exit guard);
//  - the bend before crossroad 85: a car that spawned before a bend drove into the sweep of a
//    car coming round it;
//  - the bend past crossroad 411 (session 31): two cars meeting there each held inside the
//    other's sweep.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "coopnav/infrastructure/crossroad_owner.hpp"
#include "coopnav/kinematics/footprint.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/vehicle/onboard.hpp"
#include "onboard_harness.hpp"
#include "shared_maps.hpp"

namespace coopnav::vehicle::test
{
namespace
{

constexpr double kDt = 0.05;

// Loaded once for every scene (a few seconds); null where ../shared/maps is absent.
const map::CityMap * krems()
{
  static const std::string path = coopnav::testing::shared_map("krems.osm");
  static const std::unique_ptr<map::CityMap> city =
    path.empty() ? nullptr : std::make_unique<map::CityMap>(map::load_city(path));
  return city.get();
}

// The same with each crossroad's stop lines solved alone (StopLineParams::cluster_lane_m 0, as
// until session 28), where the 139 scene is the standoff the rule solves.
const map::CityMap * krems_each_crossroad_alone()
{
  static const std::string path = coopnav::testing::shared_map("krems.osm");
  static const std::unique_ptr<map::CityMap> city = [] {
    map::StopLineParams alone;
    alone.cluster_lane_m = 0.0;
    return path.empty() ? nullptr : std::make_unique<map::CityMap>(map::load_city(path, alone));
  }();
  return city.get();
}

struct SceneRun
{
  int overlaps{0};          ///< steps at which the two bodies touched
  double min_gap_m{2.0};    ///< closest the bodies came (to 5 cm; 2 = never closer)
  bool a_arrived{false};
  bool b_arrived{false};
  int b_lane_exit_waits{0};
};

// a and b drive their trips for up to `horizon_s`; each hears the other every step, and the
// crossroad owner (one for every crossroad of both, messages delivered at once) both. The
// owner's slot tables reach `a` only from `a_slots_from_s` on (as if other cars at its
// crossroads came first).
SceneRun run_scene(const map::CityMap & city, const scenario::Trip & ta, const scenario::Trip & tb,
                   double horizon_s, double a_slots_from_s = 0.0)
{
  const OnboardParams params;
  Onboard a(city, ta, params);
  Onboard b(city, tb, params);
  a.on_route(b.route_message(0.0));
  b.on_route(a.route_message(0.0));
  std::set<std::uint32_t> crossroads;
  for (const Onboard * car : {&a, &b}) {
    for (const auto & pass : car->itinerary().crossroads()) {
      crossroads.insert(pass.node);
    }
  }
  infrastructure::CrossroadOwner owner(0, {crossroads.begin(), crossroads.end()}, infrastructure::OwnerParams{});
  own_all(a);
  own_all(b);
  SceneRun run;
  for (int k = 0; k < static_cast<int>(horizon_s / kDt) && !(a.ended() && b.ended()); ++k) {
    const double now = k * kDt;
    // A car is heard once it is on the road (the second one spawns where the first did).
    for (Onboard * car : {&a, &b}) {
      Onboard & other = car == &a ? b : a;
      if (car->departed() && !car->ended()) {
        const wire::VehicleState st = car->state_message(now);
        other.on_state(st, now);
        owner.on_route(car->route_message(now));
        owner.on_state(st, now);
      }
    }
    const auto out = owner.step(now);
    for (const auto & order : out.orders) {
      for (Onboard * car : {&a, &b}) {
        if (const auto ack = car->on_order(order, now)) {  // none if the order is not for it
          owner.on_ack(*ack, now);
        }
      }
    }
    for (const auto & table : out.slots) {
      if (now >= a_slots_from_s) {
        a.on_slots(table, now);
      }
      b.on_slots(table, now);
    }
    a.step(now, kDt);
    b.step(now, kDt);
    for (Onboard * car : {&a, &b}) {
      for (const auto & r : car->take_releases()) {
        owner.on_release(r);
      }
    }
    if (!a.departed() || !b.departed() || a.ended() || b.ended()) {
      continue;
    }
    const auto & x = a.car_state();
    const auto & y = b.car_state();
    const kinematics::PlacedFootprint fa{kinematics::Footprint::from(a.car_params()), x.x_m, x.y_m, x.theta_rad};
    const kinematics::PlacedFootprint fb{kinematics::Footprint::from(b.car_params()), y.x_m, y.y_m, y.theta_rad};
    if (kinematics::footprints_overlap(fa, fb)) {
      ++run.overlaps;
    }
    for (double gap = 0.0; gap < std::min(run.min_gap_m, 2.0); gap += 0.05) {
      if (kinematics::footprints_overlap(fa, fb, gap)) {
        run.min_gap_m = gap;
        break;
      }
    }
  }
  run.a_arrived = a.ended();
  run.b_arrived = b.ended();
  run.b_lane_exit_waits = b.counters().lane_exit_waits;
  return run;
}

// Agent 48 of seed 3 comes to crossroad 139 on lane 422 and crosses it and 149 (1 m further)
// onto lane 453; dynamic obstacle 28 comes from lane 48 and turns right onto lane 421, alongside
// 422. With each crossroad's stop lines solved alone, the obstacle's corridor leaves lane 48
// before 139 and sweeps within 2 cm of the agent standing at its stop line, so the obstacle
// holds for it; the agent gave way to the obstacle (rule 2) until the run's cut. Over
// departures that bring them there together or apart: both arrive, the bodies never touch,
// and in some the obstacle held for the agent. With the stop lines of the 149/139 cluster (the
// default since session 28) the agent waits 1.7 m further back: no hold is needed.
TEST(KremsStandoffs, Crossroad139AgentAndDynamicObstacleDoNotWaitForEachOther)
{
  const map::CityMap * city = krems();
  if (city == nullptr) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  for (const map::CityMap * map : {krems_each_crossroad_alone(), city}) {
    const bool alone = map != city;
    int held = 0;
    for (double later_s = -16.0; later_s <= 2.0; later_s += 1.0) {
      SCOPED_TRACE("the obstacle sets off " + std::to_string(later_s) + " s after the agent" +
                   (alone ? ", each crossroad's stop lines alone" : ""));
      const scenario::Trip agent = trip_along(*map, 48, {422, 423, 453}, std::max(0.0, -later_s), false);
      const scenario::Trip obstacle = trip_along(*map, 28, {51, 48, 421}, std::max(0.0, later_s), true);
      const SceneRun run = run_scene(*map, agent, obstacle, 120.0);
      std::printf("139%s, %.0f s later: agent arrived %d, obstacle %d (lane-exit waits %d), overlaps %d, "
                  "closest %.2f m\n", alone ? " (alone)" : "", later_s, run.a_arrived, run.b_arrived,
                  run.b_lane_exit_waits, run.overlaps, run.min_gap_m);
      EXPECT_TRUE(run.a_arrived && run.b_arrived);
      EXPECT_EQ(run.overlaps, 0);
      held += run.b_lane_exit_waits;
    }
    if (alone) {
      EXPECT_GT(held, 0) << "the scene did not bring the obstacle to hold for the agent";
    }
  }
}

// Agent 45 of seed 5 turns round in the dead-end stub 431 (lane 934 in, 935 out: a forward-only
// loop across both lanes); dynamic obstacle 72 follows it in a few seconds later and turns
// round too. Whenever the obstacle sets off, the bodies never touch and both arrive.
TEST(KremsStandoffs, DeadEnd431TwoCarsTurningRoundNeverTouch)
{
  const map::CityMap * city = krems();
  if (city == nullptr) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  for (const double later_s : {3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 14.0}) {
    SCOPED_TRACE("the obstacle sets off " + std::to_string(later_s) + " s after the agent");
    const scenario::Trip agent = trip_along(*city, 45, {934, 935}, 0.0, false);
    const scenario::Trip obstacle = trip_along(*city, 72, {934, 935, 84}, later_s, true);
    const SceneRun run = run_scene(*city, agent, obstacle, 120.0);
    std::printf("431, %.0f s later: obstacle arrived %d, overlaps %d, closest %.2f m\n", later_s,
                run.b_arrived, run.overlaps, run.min_gap_m);
    EXPECT_TRUE(run.b_arrived);
    EXPECT_EQ(run.overlaps, 0);
  }
}

// Agent 69 of seed 6 turns round in the dead end 374 (lane 897 in, 898 out) and drives back to
// crossroad 373; agent 80 follows it in on the same lanes, its trip ending in the dead end. 80
// does not loop, so it has no lane-exit guard, and 69 swinging across its lane was neither its
// leader nor a car of its lane: it drove at 9.8 m/s into 69's loop. Its trip now ends before
// the loop's sweep (the lane's turn-round setback, 14 m). Whenever 80 sets off, both arrive
// and the bodies never touch (13-15 s later they did, before).
TEST(KremsStandoffs, DeadEnd374ATripEndingInTheDeadEndEndsClearOfACarTurningRoundThere)
{
  const map::CityMap * city = krems();
  if (city == nullptr) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  for (double later_s = 1.0; later_s <= 20.0; later_s += 1.0) {
    SCOPED_TRACE("agent 80 sets off " + std::to_string(later_s) + " s after agent 69");
    const scenario::Trip turning = trip_along(*city, 69, {831, 841, 897, 898}, 0.0, false);
    const scenario::Trip ending = trip_along(*city, 80, {831, 841, 897}, later_s, false);
    const SceneRun run = run_scene(*city, turning, ending, 120.0);
    std::printf("374, %.0f s later: both arrived %d, overlaps %d, closest %.2f m\n", later_s,
                run.a_arrived && run.b_arrived, run.overlaps, run.min_gap_m);
    EXPECT_TRUE(run.a_arrived && run.b_arrived);
    EXPECT_EQ(run.overlaps, 0);
  }
}

// Agent 6 of seed 2 (N = 50) comes round the bend at the end of lane 286 towards crossroad
// 85, whose corridor leaves its lane; agent 48 spawns 3 m before the same bend on lane 285, the
// other way. It spawned when 6 was 21 m away (the spawn check's 20 m), was past its lane-exit
// hold from the start, and drove into 6's sweep. Whenever it departs, it waits for the sweep.
TEST(KremsStandoffs, Bend85ACarSpawningBeforeABendWaitsForTheCarComingRoundIt)
{
  const map::CityMap * city = krems();
  if (city == nullptr) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  for (double later_s = 14.0; later_s <= 21.0; later_s += 0.5) {
    SCOPED_TRACE("agent 48 departs " + std::to_string(later_s) + " s after agent 6");
    const scenario::Trip coming = trip_along(*city, 6, {286, 284}, 0.0, false);
    const scenario::Trip spawning = trip_along(*city, 48, {285, 300, 53}, later_s, false);
    const SceneRun run = run_scene(*city, coming, spawning, 120.0);
    std::printf("85, %.1f s later: both arrived %d, overlaps %d, closest %.2f m\n", later_s,
                run.a_arrived && run.b_arrived, run.overlaps, run.min_gap_m);
    EXPECT_TRUE(run.a_arrived && run.b_arrived);
    EXPECT_EQ(run.overlaps, 0);
  }
}

// Agent 46 of seed 3 (N = 100) comes to crossroad 139 on lane 422 and turns left onto lane
// 49; dynamic obstacle 27 comes the other way on lane 48 and turns right onto lane 421, beside
// 422, its body swinging over 422 just past the agent's stop line. The obstacle held for the
// agent coming in, and went once the agent stood at its stop line, clear of the swing; the
// agent's slot then opened and it set off into the swing: the two touched, in two runs of
// four. The obstacle is past its own region of 139 by then, so the crossroad rule did not see
// it; the agent now checks its way in from the stop line to the region's exit against
// uncontrolled cars. Over departures and slots that come late (the owner's other cars):
// both arrive, the bodies never touch (without the check, 16 of these 24 scenes touched).
TEST(KremsStandoffs, Crossroad139AnAgentDoesNotSetOffIntoTheSwingOfAnUncontrolledCarsTurn)
{
  const map::CityMap * city = krems();
  if (city == nullptr) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  for (double later_s = -6.0; later_s <= 4.0; later_s += 2.0) {
    for (double slots_from_s = 10.0; slots_from_s <= 22.0; slots_from_s += 4.0) {
      SCOPED_TRACE("the obstacle sets off " + std::to_string(later_s) + " s after the agent, whose slots "
                   "come from t = " + std::to_string(slots_from_s) + " s");
      const scenario::Trip agent = trip_along(*city, 46, {446, 428, 422, 49}, std::max(0.0, -later_s), false);
      const scenario::Trip obstacle = trip_along(*city, 27, {162, 51, 48, 421}, std::max(0.0, later_s), true);
      const SceneRun run = run_scene(*city, agent, obstacle, 150.0, slots_from_s);
      std::printf("139 left turn, %.0f s later, slots from %.0f s: both arrived %d, overlaps %d, closest %.2f m\n",
                  later_s, slots_from_s, run.a_arrived && run.b_arrived, run.overlaps, run.min_gap_m);
      EXPECT_TRUE(run.a_arrived && run.b_arrived);
      EXPECT_EQ(run.overlaps, 0);
    }
  }
}

// Agents 109 and 123 of N = 150, seed 1, on the street between Krems 289 and 411 in opposite
// directions (109 on lane 758 towards 411, 123 on 759 from it, having turned there from 384):
// a narrow bend where both bodies leave their lanes. Each held before its lane exit inside the
// other's sweep and waited for the other from t = 70 s to the run's cut. A hold was chosen
// clear of the sweeps of the lanes beside as a car on the lane alone drives them; 123's trip
// turns onto 759 at 411, 18 m before the bend, and its corridor sweeps 109's hold. The holds
// are now clear of the sweeps of every trip through the lane beside (each lane before and
// after it). Over departures that bring them there together or apart: both arrive, the
// bodies never touch (before: the two waited for good in 6 of these 17, 123 setting off 2-12 s
// after 109).
TEST(KremsStandoffs, Bend411TwoCarsMeetingAtANarrowBendDoNotWaitForEachOther)
{
  const map::CityMap * city = krems();
  if (city == nullptr) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  for (double later_s = -12.0; later_s <= 20.0; later_s += 2.0) {
    SCOPED_TRACE("123 sets off " + std::to_string(later_s) + " s after 109");
    const scenario::Trip towards = trip_along(*city, 109, {758, 385}, std::max(0.0, -later_s), false);
    const scenario::Trip from = trip_along(*city, 123, {384, 759, 760}, std::max(0.0, later_s), false);
    const SceneRun run = run_scene(*city, towards, from, 150.0);
    std::printf("411 bend, %.0f s later: both arrived %d, overlaps %d, closest %.2f m\n", later_s,
                run.a_arrived && run.b_arrived, run.overlaps, run.min_gap_m);
    EXPECT_TRUE(run.a_arrived && run.b_arrived);
    EXPECT_EQ(run.overlaps, 0);
  }
}

}  // namespace
}  // namespace coopnav::vehicle::test
