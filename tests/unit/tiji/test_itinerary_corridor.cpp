// Corridors from map itineraries (fillets at vertices), and DL-Tiji on Krems itineraries.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "coopnav/core/angles.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/scenario/scenario.hpp"
#include "coopnav/tiji/itinerary_corridor.hpp"
#include "coopnav/tiji/setup.hpp"
#include "corridor_check.hpp"
#include "shared_maps.hpp"

namespace tiji = coopnav::tiji;
namespace map = coopnav::map;
namespace kin = coopnav::kinematics;
using coopnav::core::kPi;

namespace
{

// Largest change of heading between consecutive segments [rad].
double max_heading_step(const tiji::Corridor & c)
{
  double worst = 0.0;
  const auto & p = c.points();
  for (std::size_t i = 1; i + 1 < p.size(); ++i) {
    const auto a = p[i] - p[i - 1];
    const auto b = p[i + 1] - p[i];
    worst = std::max(worst, std::abs(coopnav::core::angle_diff(std::atan2(b.y(), b.x()),
                                                               std::atan2(a.y(), a.x()))));
  }
  return worst;
}

}  // namespace

TEST(ItineraryCorridor, FilletsTheCornerWithTheLargestArcThatFits)
{
  const auto it = map::Itinerary::from_polyline({{0, 0}, {30, 0}, {30, 30}}, 3.5);
  const tiji::Corridor c = tiji::corridor_from_itinerary(it);
  // Each fillet may use half of each piece: tangent 15 m, radius 15 m (below the 25 m cap).
  EXPECT_NEAR(c.length_m(), 15.0 + 15.0 * kPi / 2 + 15.0, 0.05);
  EXPECT_NEAR(c.points().front().x(), 0.0, 1e-9);
  EXPECT_NEAR(c.points().back().y(), 30.0, 1e-9);
  EXPECT_NEAR(c.curvature_1pm(15.0 + 15.0 * kPi / 4), 1.0 / 15.0, 0.005);
  EXPECT_NEAR(c.curvature_1pm(5.0), 0.0, 1e-9);
  EXPECT_LE(max_heading_step(c), 0.5 / 15.0 + 1e-6);  // step 0.5 m on a 15 m arc
  EXPECT_DOUBLE_EQ(c.lane_width_m(20.0), 3.5);
}

TEST(ItineraryCorridor, CapsTheRadiusAndTurnsRight)
{
  const auto it = map::Itinerary::from_polyline({{0, 0}, {200, 0}, {200, -200}}, 3.0);
  const tiji::Corridor c = tiji::corridor_from_itinerary(it);
  EXPECT_NEAR(c.curvature_1pm(200.0 - 25.0 + 25.0 * kPi / 4), -1.0 / 25.0, 0.003);
  EXPECT_NEAR(c.length_m(), 2 * 175.0 + 25.0 * kPi / 2, 0.05);
}

// A U-turn between two lanes 3 m apart becomes a forward-only loop of the requested radius:
// continuous heading, curvature 1 / r_u on the loop, back on the outgoing lane after it.
TEST(ItineraryCorridor, UTurnBecomesALoop)
{
  const auto it = map::Itinerary::from_polyline({{0, 0}, {50, 0}, {50, 3}, {0, 3}}, 3.0);
  const tiji::Corridor cusp = tiji::corridor_from_itinerary(it);  // off: the W3 cusp
  EXPECT_GT(cusp.max_abs_curvature_1pm(0.0, cusp.length_m()), 1.0);
  tiji::CorridorOptions o;
  o.u_turn_radius_m = 4.5;
  const tiji::Corridor c = tiji::corridor_from_itinerary(it, 0.0, 1e18, o);
  EXPECT_LE(max_heading_step(c), 0.5 / 4.5 + 1e-6);
  EXPECT_NEAR(c.max_abs_curvature_1pm(0.0, c.length_m()), 1.0 / 4.5, 0.01);
  // The 3 m connector is merged into one corner at its middle (50, 1.5), so the pieces run
  // from the lanes' far ends to it: the loop turns by the corner's angle and ends where the
  // itinerary does.
  const double turn = kPi - 2.0 * std::atan2(1.5, 50.0);
  EXPECT_NEAR(coopnav::core::angle_diff(c.heading_rad(c.length_m()), c.heading_rad(0.0)), turn,
              1e-6);
  EXPECT_NEAR((c.points().back() - coopnav::core::Vec2(0, 3)).norm(), 0.0, 1e-9);
  // Centred on the corner: it reaches r_u beyond it, r_u to either side of the pieces, and the
  // corridor is back on the outgoing piece sqrt(3) r_u after the corner.
  double x_max = 0.0;
  double y_min = 0.0;
  for (const auto & q : c.points()) {
    x_max = std::max(x_max, q.x());
    y_min = std::min(y_min, q.y());
  }
  EXPECT_NEAR(x_max, 50.0 + 4.5, 0.05);
  EXPECT_NEAR(y_min, 1.5 - 4.5, 0.1);
  const auto back = c.project({30.0, 1.5 + 1.5 * 20.0 / 50.0});
  EXPECT_NEAR(back.lateral_m, 0.0, 0.02);
  // Pieces too short for the loop to start sqrt(3) r_u = 7.8 m before the corner (half of the
  // 12 m pieces is 6 m): the same radius, the loop moved past the corner, heading continuous.
  const auto stub = map::Itinerary::from_polyline({{0, 0}, {12, 0}, {12, 3}, {0, 3}}, 3.0);
  const tiji::Corridor moved = tiji::corridor_from_itinerary(stub, 0.0, 1e18, o);
  EXPECT_NEAR(moved.max_abs_curvature_1pm(0.0, moved.length_m()), 1.0 / 4.5, 0.01);
  EXPECT_LE(max_heading_step(moved), 0.5 / 4.5 + 1e-6);
  double x_far = 0.0;
  for (const auto & q : moved.points()) {
    x_far = std::max(x_far, q.x());
  }
  EXPECT_GT(x_far, 12.0 + 4.5 + 0.5);
  EXPECT_NEAR((moved.points().back() - coopnav::core::Vec2(0, 3)).norm(), 0.0, 1e-9);
}

// The corner offset bound: the arc passes at most that far inside a sharp corner, while a
// gentle bend keeps the largest radius.
TEST(ItineraryCorridor, CornerOffsetBoundsTheRadiusOfSharpCornersOnly)
{
  tiji::CorridorOptions o;
  o.max_corner_offset_m = 2.5;
  const auto square = map::Itinerary::from_polyline({{0, 0}, {100, 0}, {100, 100}}, 3.5);
  const tiji::Corridor c = tiji::corridor_from_itinerary(square, 0.0, 1e18, o);
  const double r = 2.5 / (std::sqrt(2.0) - 1.0);  // 6.04 m
  EXPECT_NEAR(c.max_abs_curvature_1pm(0.0, c.length_m()), 1.0 / r, 0.01);
  double closest = 1e9;
  for (const auto & q : c.points()) {
    closest = std::min(closest, (q - coopnav::core::Vec2(100, 0)).norm());
  }
  EXPECT_NEAR(closest, 2.5, 0.03);  // the arc is sampled every 0.5 m
  // A 20 degree bend: the offset bound allows 2.5 / (1 / cos(10 deg) - 1) = 162 m, so the
  // 25 m cap applies as without the bound.
  const double a = 20.0 * kPi / 180.0;
  const auto bend =
    map::Itinerary::from_polyline({{0, 0}, {100, 0}, {100 + 100 * std::cos(a), 100 * std::sin(a)}}, 3.5);
  const tiji::Corridor b = tiji::corridor_from_itinerary(bend, 0.0, 1e18, o);
  EXPECT_NEAR(b.max_abs_curvature_1pm(0.0, b.length_m()), 1.0 / 25.0, 0.003);
}

// Away from crossroads the street bound applies, so that a bend of a two-way street keeps
// the car in its lane; at a crossroad pass the crossroad bound still lets a turn cut the
// corner; the car's smallest radius wins over the street bound.
TEST(ItineraryCorridor, StreetBendsStayInTheirLaneCrossroadTurnsMayCutTheCorner)
{
  const double a = 60.0 * kPi / 180.0;
  const std::vector<coopnav::core::Vec2> polyline{
    {0, 0}, {100, 0}, {100 + 100 * std::cos(a), 100 * std::sin(a)}};
  // Distance from the corner to the corridor's polyline (its chords, not only its samples).
  auto closest_to_corner = [](const tiji::Corridor & c) {
    const coopnav::core::Vec2 corner(100, 0);
    double closest = 1e9;
    const auto & p = c.points();
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      const coopnav::core::Vec2 ab = p[i + 1] - p[i];
      const double t = std::clamp((corner - p[i]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      closest = std::min(closest, (p[i] + t * ab - corner).norm());
    }
    return closest;
  };
  tiji::CorridorOptions o;
  o.max_corner_offset_m = 2.5;
  o.street_corner_offset_m = 0.5;
  const auto street = map::Itinerary::from_polyline(polyline, 3.5);
  EXPECT_NEAR(closest_to_corner(tiji::corridor_from_itinerary(street, 0.0, 1e18, o)), 0.5, 0.03);

  // A 90-degree crossroad turn (the 60-degree bend's arc would need 9.3 m of each piece,
  // and the street anchors 16 m past the pass leave it 9 m).
  map::Itinerary::CrossroadPass pass;
  pass.node = 1;
  pass.s_m = 100.0;
  pass.entry_s_m = 98.0;
  pass.exit_s_m = 102.0;
  const auto crossing = map::Itinerary::from_polyline({{0, 0}, {100, 0}, {100, 100}}, 3.5, {pass});
  EXPECT_NEAR(closest_to_corner(tiji::corridor_from_itinerary(crossing, 0.0, 1e18, o)), 2.5, 0.03);

  o.min_corner_radius_m = 5.0;  // the bound alone would give 0.5 / (1 / cos 30 deg - 1) = 3.2 m
  const tiji::Corridor tight = tiji::corridor_from_itinerary(street, 0.0, 1e18, o);
  EXPECT_NEAR(tight.max_abs_curvature_1pm(0.0, tight.length_m()), 1.0 / 5.0, 0.01);
  EXPECT_NEAR(closest_to_corner(tight), 5.0 * (1.0 / std::cos(a / 2.0) - 1.0), 0.03);
}

// A crossroad turn sharper than 90 degrees: the corner offset bound alone would round it
// tighter than the car can turn (2.5 m offset, 120-degree turn: 2.5 / (1 / cos 60 deg - 1) =
// 2.5 m radius), and the car would swing wide of the corridor the stop lines are solved for
// (1.5 m at Krems 301). The car's smallest radius wins over the crossroad bound too.
TEST(ItineraryCorridor, CrossroadTurnsAreNoTighterThanTheCarTurns)
{
  const double a = 120.0 * kPi / 180.0;
  map::Itinerary::CrossroadPass pass;
  pass.node = 1;
  pass.s_m = 100.0;
  pass.entry_s_m = 98.0;
  pass.exit_s_m = 102.0;
  const auto sharp = map::Itinerary::from_polyline(
    {{0, 0}, {100, 0}, {100 + 100 * std::cos(a), 100 * std::sin(a)}}, 3.5, {pass});
  tiji::CorridorOptions o;
  o.max_corner_offset_m = 2.5;
  const tiji::Corridor bound_only = tiji::corridor_from_itinerary(sharp, 0.0, 1e18, o);
  EXPECT_NEAR(bound_only.max_abs_curvature_1pm(0.0, bound_only.length_m()), 1.0 / 2.5, 0.02);
  o.min_corner_radius_m = 4.7;
  const tiji::Corridor drivable = tiji::corridor_from_itinerary(sharp, 0.0, 1e18, o);
  EXPECT_NEAR(drivable.max_abs_curvature_1pm(0.0, drivable.length_m()), 1.0 / 4.7, 0.01);
}

TEST(ItineraryCorridor, CutsAStretch)
{
  const auto it = map::Itinerary::from_polyline({{0, 0}, {100, 0}}, 3.5);
  const tiji::Corridor c = tiji::corridor_from_itinerary(it, 20.0, 70.0);
  EXPECT_NEAR(c.length_m(), 50.0, 1e-9);
  EXPECT_NEAR(c.points().front().x(), 20.0, 1e-9);
  EXPECT_THROW(tiji::corridor_from_itinerary(it, 70.0, 20.0), std::invalid_argument);
}

// The itineraries the fleet drives on Krems (real OSM, scenario of 40 vehicles): DL-Tiji's MDL
// plans keep the footprint in the lane on straights, curves and crossroad turns, at several
// speeds. The raw polygon has corners of up to 90 degrees at crossroads; the fillets make them
// drivable, with radii limited by the connector lengths.
TEST(DlTijiKrems, MdlPlansAlongFleetItinerariesStayInLane)
{
  const std::string path = coopnav::testing::shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const map::CityMap city = map::load_city(path);
  coopnav::scenario::ScenarioParams sp;
  sp.vehicles = 40;
  sp.dynamic_ratio = 0.0;
  sp.max_route_m = 800.0;
  const auto trips = coopnav::scenario::make_trips(city, sp);
  tiji::testing::Sweep all;
  tiji::testing::Sweep turns;
  int passes = 0;
  int u_turn_trips = 0;
  for (std::size_t i = 0; i < trips.size(); i += 4) {
    const map::Itinerary it(city, trips[i].route);
    const tiji::Corridor corridor = tiji::corridor_from_itinerary(it);
    // A U-turn (at a dead end, or at a crossroad as the scenario's last resort) is tighter
    // than the car's smallest turning circle: it needs a three-point turn, which is not a
    // local-planning problem. Such trips are left out and counted.
    const kin::CarParams car;
    const bool u_turn = corridor.max_abs_curvature_1pm(0.0, corridor.length_m()) >
                        std::tan(car.phi_max_rad) / car.wheelbase_m;
    if (u_turn) {
      ++u_turn_trips;
      continue;
    }
    const tiji::Setup setup(corridor);
    const auto & c = setup.corridor();
    const tiji::testing::Sweep whole = tiji::testing::sweep(setup, 0.0, 1e18, 10.0);
    all.plans += whole.plans;
    all.successes += whole.successes;
    all.split += whole.split;
    for (const auto & pass : it.crossroads()) {
      const double entry = c.project(it.position(pass.entry_s_m)).s_m;
      const double exit = c.project(it.position(pass.exit_s_m)).s_m;
      const tiji::testing::Sweep t = tiji::testing::sweep(setup, entry - 25.0, exit + 2.0, 2.5);
      turns.plans += t.plans;
      turns.successes += t.successes;
      turns.split += t.split;
      ++passes;
    }
  }
  std::printf("Krems itineraries (%d needing a U-turn left out): %d/%d MDL plans succeeded (%d "
              "split); across %d crossroad passes: %d/%d (%d split)\n",
              u_turn_trips, all.successes, all.plans, all.split, passes, turns.successes,
              turns.plans, turns.split);
  ASSERT_GT(passes, 10);
  EXPECT_GE(all.successes, all.plans * 98 / 100);
  EXPECT_GE(turns.successes, turns.plans * 98 / 100);
}
