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
