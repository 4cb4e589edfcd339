// Scenario: the fleet's trips are deterministic, valid routes without U-turns, and the
// crossroad ownership is a partition.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include <gtest/gtest.h>

#include "coopnav/map/city_map.hpp"
#include "coopnav/routing/routing.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "shared_maps.hpp"

namespace coopnav::scenario::test
{
namespace
{

const map::CityMap & grid4()
{
  static const map::CityMap city = map::load_city("grid:4x4");
  return city;
}

const map::CityMap & grid3()
{
  static const map::CityMap city = map::load_city("grid:3x3");
  return city;
}

// Krems from ../shared/maps, loaded once; nullptr where it is absent (the test is skipped).
const map::CityMap * krems()
{
  static const std::optional<map::CityMap> city = []() -> std::optional<map::CityMap> {
    const std::string path = coopnav::testing::shared_map("krems.osm");
    return path.empty() ? std::nullopt : std::optional<map::CityMap>(map::load_city(path));
  }();
  return city ? &*city : nullptr;
}

// The Krems obstacle fleet's trips (50 vehicles, routes up to 800 m) for one seed.
std::vector<Trip> krems_fleet(std::uint64_t seed)
{
  ScenarioParams p;
  p.vehicles = 50;
  p.max_route_m = 800.0;
  p.seed = seed;
  return make_trips(*krems(), p);
}

// Every structural promise of a trip on `city`.
void expect_valid_trip(const map::CityMap & city, const Trip & t)
{
  const auto & tg = city.tg();
  SCOPED_TRACE("vehicle " + std::to_string(t.vehicle_id));
  const auto & r = t.route;
  ASSERT_GE(r.edges.size(), 2u);  // a start lane and a different goal lane
  ASSERT_EQ(r.nodes.size(), r.edges.size() + 1);
  EXPECT_EQ(r.edges.front(), t.start_edge);
  EXPECT_EQ(r.edges.back(), t.goal_edge);
  EXPECT_NE(t.start_edge, t.goal_edge);
  double cost = 0.0;
  for (std::size_t i = 0; i < r.edges.size(); ++i) {
    const auto & e = tg.edge(r.edges[i]);
    EXPECT_EQ(e.from, r.nodes[i]) << "edge " << i;
    EXPECT_EQ(e.to, r.nodes[i + 1]) << "edge " << i;
    cost += e.length_m;
    if (i > 0) {
      EXPECT_NE(tg.edge(r.edges[i - 1]).street, e.street) << "U-turn at edge " << i;
    }
  }
  EXPECT_NEAR(r.cost_m, cost, 1e-6);
}

bool same_trips(const std::vector<Trip> & a, const std::vector<Trip> & b)
{
  if (a.size() != b.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Trip & x = a[i];
    const Trip & y = b[i];
    if (x.vehicle_id != y.vehicle_id || x.dynamic_obstacle != y.dynamic_obstacle ||
        x.start_edge != y.start_edge || x.goal_edge != y.goal_edge ||
        x.route.nodes != y.route.nodes || x.route.edges != y.route.edges ||
        x.route.cost_m != y.route.cost_m || x.depart_s != y.depart_s ||
        x.v_max_mps != y.v_max_mps) {
      return false;
    }
  }
  return true;
}

TEST(Scenario, SameParamsGiveIdenticalTrips)
{
  ScenarioParams p;
  p.vehicles = 30;
  p.seed = 12345;
  const auto a = make_trips(grid4(), p);
  const auto b = make_trips(grid4(), p);
  ASSERT_EQ(a.size(), 30u);
  EXPECT_TRUE(same_trips(a, b));
  // From a copy of the map loaded again: still the same (nothing depends on addresses).
  const map::CityMap again = map::load_city("grid:4x4");
  EXPECT_TRUE(same_trips(a, make_trips(again, p)));
  // Another seed draws another fleet.
  p.seed = 12346;
  EXPECT_FALSE(same_trips(a, make_trips(grid4(), p)));
}

TEST(Scenario, DynamicObstacleCountIsRoundedShare)
{
  struct Case
  {
    int n;
    double ratio;
    std::size_t expected;  // round(n * ratio), halves away from zero
  };
  const Case cases[] = {{20, 0.25, 5}, {10, 0.25, 3}, {7, 0.5, 4}, {9, 0.3, 3},
                        {12, 0.0, 0},  {12, 1.0, 12}, {3, 0.1, 0}, {1, 0.5, 1}};
  for (const auto & c : cases) {
    ScenarioParams p;
    p.vehicles = c.n;
    p.dynamic_ratio = c.ratio;
    p.seed = 7;
    const auto trips = make_trips(grid4(), p);
    ASSERT_EQ(trips.size(), static_cast<std::size_t>(c.n));
    const auto dynamic = static_cast<std::size_t>(
      std::count_if(trips.begin(), trips.end(), [](const Trip & t) { return t.dynamic_obstacle; }));
    EXPECT_EQ(dynamic, c.expected) << c.n << " x " << c.ratio;
  }
}

TEST(Scenario, StartLanesDistinctWhileThereAreEnough)
{
  for (const map::CityMap * city : {&grid3(), &grid4()}) {
    const auto lanes = city->tg().num_edges();
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      ScenarioParams p;
      p.vehicles = static_cast<int>(lanes);
      p.seed = seed;
      const auto trips = make_trips(*city, p);
      std::set<std::uint32_t> starts;
      for (const auto & t : trips) {
        starts.insert(t.start_edge);
      }
      EXPECT_EQ(starts.size(), lanes) << city->source() << " seed " << seed;
    }
  }
}

TEST(Scenario, RoutesAreContinuousWithoutUTurns)
{
  for (const map::CityMap * city : {&grid3(), &grid4()}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      ScenarioParams p;
      // More vehicles than lanes on grid:3x3 (24): start lanes repeat, routes stay valid.
      p.vehicles = 40;
      p.seed = seed;
      for (const auto & t : make_trips(*city, p)) {
        expect_valid_trip(*city, t);
      }
    }
  }
}

TEST(Scenario, VehicleIdsDeparturesAndSpeeds)
{
  ScenarioParams p;
  p.vehicles = 25;
  p.dynamic_ratio = 0.4;
  p.first_departure_s = 3.0;
  p.start_spacing_s = 0.25;
  p.v_max_mps = 12.0;
  p.dynamic_speed_fraction = 0.6;
  p.seed = 99;
  const auto trips = make_trips(grid4(), p);
  ASSERT_EQ(trips.size(), 25u);
  std::set<double> dynamic_speeds;
  for (std::size_t i = 0; i < trips.size(); ++i) {
    const Trip & t = trips[i];
    EXPECT_EQ(t.vehicle_id, i);
    EXPECT_NEAR(t.depart_s, 3.0 + 0.25 * static_cast<double>(i), 1e-12);
    if (t.dynamic_obstacle) {
      EXPECT_GE(t.v_max_mps, 0.6 * 12.0);
      EXPECT_LE(t.v_max_mps, 12.0);
      dynamic_speeds.insert(t.v_max_mps);
    } else {
      EXPECT_DOUBLE_EQ(t.v_max_mps, 12.0);
    }
  }
  // 10 dynamic obstacles with their own drawn speeds (not all the same value).
  EXPECT_GT(dynamic_speeds.size(), 5u);
}

// The longest trip make_trips could build from `start_edge`: start lane + A* + goal lane,
// over every goal lane on another street, U-turn-free ones only.
double longest_possible(const map::CityMap & city, std::uint32_t start_edge)
{
  const auto & tg = city.tg();
  const auto & first = tg.edge(start_edge);
  double best = 0.0;
  for (std::uint32_t g = 0; g < tg.num_edges(); ++g) {
    const auto & last = tg.edge(g);
    if (g == start_edge || last.street == first.street) {
      continue;
    }
    const auto middle = routing::astar(tg, first.to, last.from);
    if (!middle) {
      continue;
    }
    std::vector<std::uint32_t> edges{start_edge};
    edges.insert(edges.end(), middle->edges.begin(), middle->edges.end());
    edges.push_back(g);
    bool u_turn = false;
    for (std::size_t i = 1; i < edges.size(); ++i) {
      u_turn = u_turn || tg.edge(edges[i - 1]).street == tg.edge(edges[i]).street;
    }
    if (!u_turn) {
      best = std::max(best, first.length_m + middle->cost_m + last.length_m);
    }
  }
  return best;
}

TEST(Scenario, RoutesAreLongEnoughWhenPossible)
{
  // On grid:4x4 (100 m blocks) every trip has two lanes, 200 m; 450 m needs a real detour and
  // is possible from every lane, 1000 m from none.
  ScenarioParams p;
  p.vehicles = 48;
  p.min_route_m = 450.0;
  p.seed = 3;
  int possible = 0;
  for (const auto & t : make_trips(grid4(), p)) {
    const double longest = longest_possible(grid4(), t.start_edge);
    if (longest >= p.min_route_m) {
      ++possible;
      EXPECT_GE(t.route.cost_m, p.min_route_m) << "vehicle " << t.vehicle_id;
    }
  }
  EXPECT_GT(possible, 40);

  p.min_route_m = 1000.0;
  for (const auto & t : make_trips(grid4(), p)) {
    // Not possible: still a valid trip, as long as could be found.
    expect_valid_trip(grid4(), t);
    EXPECT_LE(t.route.cost_m, longest_possible(grid4(), t.start_edge) + 1e-6);
    EXPECT_GT(t.route.cost_m, 300.0);  // the longest of many draws, not a random short one
  }
}

TEST(Scenario, RoutesRespectAnUpperBound)
{
  // Every trip is at least two 100 m lanes; at most 350 m leaves a few goals per lane.
  ScenarioParams p;
  p.vehicles = 48;
  p.min_route_m = 150.0;
  p.max_route_m = 350.0;
  p.seed = 5;
  for (const auto & t : make_trips(grid4(), p)) {
    expect_valid_trip(grid4(), t);
    EXPECT_LE(t.route.cost_m, 350.0 + 1e-6) << "vehicle " << t.vehicle_id;
  }
  // Below two lanes nothing fits: the bound is soft, the shortest route drawn is taken.
  p.max_route_m = 150.0;
  for (const auto & t : make_trips(grid4(), p)) {
    expect_valid_trip(grid4(), t);
    EXPECT_LE(t.route.cost_m, 300.0 + 1e-6) << "vehicle " << t.vehicle_id;
  }
}

TEST(Scenario, AStartLaneWithOnlyTooLongRoutesGivesWayToAnother)
{
  // Krems has lanes from which every route is longer than 800 m (a 2289 m dynamic obstacle
  // kept a 50-car fleet on the road for 320 s); their vehicles start on another lane instead.
  if (!krems()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  std::set<std::uint32_t> starts;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    starts.clear();
    for (const auto & t : krems_fleet(seed)) {
      EXPECT_EQ(t.route.edges.front(), t.start_edge);
      EXPECT_LE(t.route.cost_m, 800.0) << "seed " << seed << " vehicle " << t.vehicle_id;
      starts.insert(t.start_edge);
    }
    EXPECT_EQ(starts.size(), 50u) << "start lanes still all different, seed " << seed;
  }
}

TEST(Scenario, DrawnTripsAvoidTurnLoopsAtCrossroads)
{
  // The check itself first: a 150-degree turn at a crossroad of the built-in grid does not exist,
  // a U-turn does.
  const map::CityMap & grid = grid3();
  for (std::uint32_t e = 0; e < grid.tg().num_edges(); ++e) {
    const auto & in = grid.tg().edge(e);
    for (const auto out : grid.tg().node(in.to).out_edges) {
      map::Route r;
      r.nodes = {in.from, in.to, grid.tg().edge(out).to};
      r.edges = {e, out};
      const bool back = grid.tg().edge(out).street == in.street;
      EXPECT_EQ(has_turn_loop(grid, r), back && grid.tg().node(in.to).is_crossroad());
    }
  }
  // Krems has junctions where streets meet at sharp angles: a turn there is a loop wider
  // than the junction (a dynamic obstacle's swept over a car waiting at its stop line).
  if (!krems()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    for (const auto & t : krems_fleet(seed)) {
      EXPECT_FALSE(has_turn_loop(*krems(), t.route)) << "seed " << seed << " vehicle " << t.vehicle_id;
    }
  }
}

TEST(Scenario, DrawnTripsAvoidTurningRoundInShortDeadEnds)
{
  if (!krems()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  // The check itself: turning round in Krems's shortest dead end is flagged, in its longest not.
  const auto & tg = krems()->tg();
  std::vector<std::uint32_t> into_dead_ends;
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    if (tg.node(tg.edge(e).to).is_dead_end()) {
      into_dead_ends.push_back(e);
    }
  }
  ASSERT_FALSE(into_dead_ends.empty());
  const auto by_length = [&](std::uint32_t a, std::uint32_t b) { return tg.edge(a).length_m < tg.edge(b).length_m; };
  const auto turn_round_after = [&](std::uint32_t in) {
    const std::uint32_t dead_end = tg.edge(in).to;
    map::Route r;
    r.edges = {in, tg.node(dead_end).out_edges.front()};
    r.nodes = {tg.edge(in).from, dead_end, tg.edge(r.edges[1]).to};
    return r;
  };
  const auto shortest = *std::min_element(into_dead_ends.begin(), into_dead_ends.end(), by_length);
  const auto longest = *std::max_element(into_dead_ends.begin(), into_dead_ends.end(), by_length);
  EXPECT_TRUE(has_short_dead_end_turn(*krems(), turn_round_after(shortest)));
  EXPECT_FALSE(has_short_dead_end_turn(*krems(), turn_round_after(longest)));
  EXPECT_FALSE(has_short_dead_end_turn(grid3(), map::Route{{0, 1, 2}, {0, 2}, 0.0}));
  // Dead end 404, 30.7 m behind crossroad 66: a car that turned round there waited at the stop
  // line of lane 219 1.3 m from the centre of lane 218, and a car turning in ran into it (N = 100,
  // seed 10). Longer than the 25 m that stood for a short stub until session 29.
  ASSERT_EQ(tg.edge(218).to, 404u);
  ASSERT_EQ(tg.edge(219).from, 404u);
  ASSERT_GT(tg.edge(218).length_m, 25.0);
  EXPECT_TRUE(has_short_dead_end_turn(*krems(), turn_round_after(218)));
  std::size_t short_turns = 0;
  std::size_t under_25m = 0;
  for (const std::uint32_t in : into_dead_ends) {
    const map::Route r = turn_round_after(in);
    short_turns += has_short_dead_end_turn(*krems(), r) ? 1 : 0;
    under_25m += std::min(tg.edge(r.edges[0]).length_m, tg.edge(r.edges[1]).length_m) < 25.0 ? 1 : 0;
  }
  std::printf("krems: %zu of %zu dead-end lanes too short to turn round in (%zu shorter than 25 m)\n", short_turns,
              into_dead_ends.size(), under_25m);
  // The fleets: CI's 50 cars, and the N = 100 bench fleets whose agent 55 turned round in a
  // 15.4 m stub into a car turning in (seed 1) and whose agent 82 turned round at 404 (seed 10).
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    for (const auto & t : krems_fleet(seed)) {
      EXPECT_FALSE(has_short_dead_end_turn(*krems(), t.route)) << "seed " << seed << " vehicle " << t.vehicle_id;
    }
  }
  for (const std::uint64_t seed : {1u, 10u}) {
    ScenarioParams bench;
    bench.vehicles = 100;
    bench.max_route_m = 300.0;
    bench.seed = seed;
    for (const auto & t : make_trips(*krems(), bench)) {
      EXPECT_FALSE(has_short_dead_end_turn(*krems(), t.route)) << "N = 100 seed " << seed << ", vehicle " << t.vehicle_id;
    }
  }
}

TEST(Scenario, TripsEndingInADeadEndEndBeforeTheLoopOfACarTurningRound)
{
  // One street between two dead ends: a trip ends the loop's sweep (and its clearance) before
  // the lane's end, so that a car turning round there never reaches it (Krems 374, seed 6).
  const map::CityMap line = map::load_city("grid:1x2");
  for (std::uint32_t e = 0; e < line.tg().num_edges(); ++e) {
    const auto setback = goal_setback_m(line, e, line.stop_line_params().car_length_m);
    ASSERT_TRUE(setback.has_value()) << "lane " << e;
    EXPECT_DOUBLE_EQ(*setback, line.crossroad_limits(e).turn_round_setback_m);
    // The loop swings out over a turning circle before it comes back: more than the car's
    // tightest turning radius, plus its length, back from the end.
    const auto & car = line.stop_line_params();
    EXPECT_GT(*setback, car.wheelbase_m / std::tan(car.max_steer_rad) + car.car_length_m);
  }
  if (!krems()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const auto & tg = krems()->tg();
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    if (tg.node(tg.edge(e).to).is_dead_end() && krems()->crossroad_limits(e).turn_round_capped) {
      EXPECT_FALSE(has_room_to_stop(*krems(), e)) << "lane " << e;
    }
  }
}

TEST(Scenario, DrawnTripsEndWhereTheCarFitsBeforeTheStopLine)
{
  // The check: on the grid every lane is long enough; on Krems the 1 m lane 424 between
  // crossroads 149 and 139 (a trip ended on it there, into a car turning at 139) is not.
  for (std::uint32_t e = 0; e < grid3().tg().num_edges(); ++e) {
    EXPECT_TRUE(has_room_to_stop(grid3(), e));
  }
  if (!krems()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const auto & tg = krems()->tg();
  std::size_t without_room = 0;
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    if (tg.node(tg.edge(e).to).is_crossroad() && tg.edge(e).lane_length_m < 2.0) {
      EXPECT_FALSE(has_room_to_stop(*krems(), e)) << "lane " << e;
    }
    without_room += has_room_to_stop(*krems(), e) ? 0 : 1;
  }
  EXPECT_GT(without_room, 0u);
  EXPECT_LT(without_room, tg.num_edges() / 4) << "most lanes take a trip's end";
  ScenarioParams bench;
  bench.vehicles = 100;
  bench.max_route_m = 300.0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    bench.seed = seed;
    for (const auto & t : make_trips(*krems(), bench)) {
      EXPECT_TRUE(has_room_to_stop(*krems(), t.goal_edge)) << "seed " << seed << " vehicle " << t.vehicle_id;
    }
  }
}

TEST(Scenario, NoVehicles)
{
  ScenarioParams p;
  p.vehicles = 0;
  EXPECT_TRUE(make_trips(grid3(), p).empty());
}

TEST(Scenario, BadInputThrows)
{
  ScenarioParams p;
  p.vehicles = -1;
  EXPECT_THROW(make_trips(grid3(), p), ScenarioError);
  // grid:1x2 is one street: every other lane is on the same street, so no trip exists.
  const map::CityMap line = map::load_city("grid:1x2");
  p.vehicles = 1;
  EXPECT_THROW(make_trips(line, p), ScenarioError);
}

TEST(Scenario, CrossroadOwnershipIsAPartition)
{
  for (const map::CityMap * city : {&grid3(), &grid4()}) {
    const auto & tg = city->tg();
    std::set<std::uint32_t> crossroads;
    for (std::uint32_t n = 0; n < tg.num_nodes(); ++n) {
      if (tg.node(n).is_crossroad()) {
        crossroads.insert(n);
      }
    }
    ASSERT_FALSE(crossroads.empty());
    for (int owners = 1; owners <= 5; ++owners) {
      std::map<std::uint32_t, int> times_owned;
      for (int o = 0; o < owners; ++o) {
        for (const auto c : owned_crossroads(*city, static_cast<std::uint32_t>(o), owners)) {
          ++times_owned[c];
          EXPECT_EQ(crossroad_owner(*city, c, owners), static_cast<std::uint32_t>(o));
        }
      }
      EXPECT_EQ(times_owned.size(), crossroads.size()) << owners << " owners";
      for (const auto c : crossroads) {
        EXPECT_EQ(times_owned[c], 1) << "crossroad " << c << ", " << owners << " owners";
        EXPECT_LT(crossroad_owner(*city, c, owners), static_cast<std::uint32_t>(owners));
        // The grids have no lane short enough to join two crossroads: id modulo owners.
        EXPECT_EQ(crossroad_owner(*city, c, owners), c % static_cast<std::uint32_t>(owners));
      }
      // Nobody outside 0..owners-1 owns anything.
      EXPECT_TRUE(owned_crossroads(*city, static_cast<std::uint32_t>(owners), owners).empty());
    }
  }
}

// Two crossroads a car cannot wait between need both slots at once; from two owners they came
// on separate rounds and lapsed in turn (Krems 288/87 and 34/35 at N = 100, session 24).
TEST(Scenario, CrossroadsJoinedByAShortLaneHaveOneOwner)
{
  if (krems() == nullptr) {
    GTEST_SKIP() << "shared map krems.osm not found";
  }
  const auto & tg = krems()->tg();
  const auto groups = ownership_groups(*krems());
  int short_lanes = 0;
  for (const auto & e : tg.edges()) {
    if (e.lane_length_m < kJointOwnershipLaneM && tg.node(e.from).is_crossroad() &&
        tg.node(e.to).is_crossroad()) {
      ++short_lanes;
      EXPECT_EQ(groups[e.from], groups[e.to]);
      for (int owners = 2; owners <= 4; ++owners) {
        EXPECT_EQ(crossroad_owner(*krems(), e.from, owners), crossroad_owner(*krems(), e.to, owners))
            << "crossroads " << e.from << " and " << e.to << ", lane " << e.lane_length_m << " m";
      }
    }
  }
  EXPECT_GT(short_lanes, 0);
  for (const auto & [a, b] : {std::pair{288u, 87u}, std::pair{34u, 35u}}) {
    EXPECT_EQ(crossroad_owner(*krems(), a, 2), crossroad_owner(*krems(), b, 2)) << a << "/" << b;
  }
  // A group's id is its smallest member, and still a partition of the crossroads.
  std::size_t owned = 0;
  for (std::uint32_t o = 0; o < 2; ++o) {
    owned += owned_crossroads(*krems(), o, 2).size();
  }
  EXPECT_EQ(owned, tg.num_crossroads());
  for (std::uint32_t n = 0; n < groups.size(); ++n) {
    EXPECT_LE(groups[n], n);
    EXPECT_EQ(groups[groups[n]], groups[n]);
  }
}

// fleet.trips: pinned routes are driven exactly; everything else is drawn as without pins.
TEST(Scenario, PinnedTripsAreDrivenExactlyAndLeaveTheOthersAlone)
{
  ScenarioParams p;
  p.vehicles = 6;
  p.dynamic_ratio = 0.5;
  p.seed = 11;
  const auto drawn = make_trips(grid3(), p);
  // grid:3x3 node r*3+c: 3-4-5 crosses the centre west to east, 1-4-7 south to north.
  p.pinned_routes = {{3, 4, 5}, {1, 4, 7}};
  const auto pinned = make_trips(grid3(), p);
  ASSERT_EQ(pinned.size(), drawn.size());
  const std::vector<std::vector<std::uint32_t>> want = {{3, 4, 5}, {1, 4, 7}};
  for (std::size_t i = 0; i < 2; ++i) {
    const Trip & t = pinned[i];
    expect_valid_trip(grid3(), t);
    EXPECT_EQ(t.route.nodes, want[i]);
    EXPECT_NEAR(t.route.cost_m, 200.0, 1e-6);  // two 100 m blocks
    EXPECT_EQ(t.dynamic_obstacle, drawn[i].dynamic_obstacle);
    EXPECT_EQ(t.depart_s, drawn[i].depart_s);
    EXPECT_EQ(t.v_max_mps, drawn[i].v_max_mps);
  }
  const std::vector<Trip> rest_pinned(pinned.begin() + 2, pinned.end());
  const std::vector<Trip> rest_drawn(drawn.begin() + 2, drawn.end());
  EXPECT_TRUE(same_trips(rest_pinned, rest_drawn));
  // Longer pins, and a pin may repeat a drawn start lane (vehicles then wait for each other).
  p.pinned_routes = {{0, 1, 2, 5, 8}};
  const auto one = make_trips(grid3(), p);
  expect_valid_trip(grid3(), one[0]);
  EXPECT_EQ(one[0].route.edges.size(), 4u);
}

TEST(Scenario, ParseNodePath)
{
  EXPECT_EQ(parse_node_path("3-4-5"), (std::vector<std::uint32_t>{3, 4, 5}));
  EXPECT_EQ(parse_node_path("120"), (std::vector<std::uint32_t>{120}));
  for (const char * bad : {"", "-", "3-", "-3", "3--4", "3-x", "3 4", "3-4 ", "+3-4", "3.0-4",
                           "1234567890-1"}) {
    EXPECT_THROW(parse_node_path(bad), ScenarioError) << "'" << bad << "'";
  }
}

TEST(Scenario, BadPinsThrowNamingTheEntry)
{
  auto message = [](std::vector<std::vector<std::uint32_t>> pins, int vehicles) {
    ScenarioParams p;
    p.vehicles = vehicles;
    p.pinned_routes = std::move(pins);
    try {
      make_trips(grid3(), p);
    } catch (const ScenarioError & e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message({{3, 4, 5}, {1, 4, 7}}, 1),
            "fleet.trips: 2 pinned trips for 1 vehicles (fleet.vehicles)");
  EXPECT_EQ(message({{3, 4, 5}, {1, 4}}, 2),
            "fleet.trips[1] (1-4): needs at least 3 nodes (a start lane and a goal lane)");
  EXPECT_EQ(message({{3, 4, 99}}, 2),
            "fleet.trips[0] (3-4-99): no node 99 on grid:3x3 (nodes 0..8)");
  EXPECT_EQ(message({{3, 4, 5}, {0, 4, 8}}, 2),
            "fleet.trips[1] (0-4-8): no lane from node 0 to node 4 on grid:3x3");
  EXPECT_EQ(message({{3, 3, 4}}, 2),
            "fleet.trips[0] (3-3-4): no lane from node 3 to node 3 on grid:3x3");
}

}  // namespace
}  // namespace coopnav::scenario::test
