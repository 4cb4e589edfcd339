// Geometric stop lines and clearing points, checked independently of their computation: the
// paths are real Itineraries through each crossroad, sampled densely, and the bodies are
// rectangles placed the way vehicles place themselves (centre on the itinerary, its heading).
#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "coopnav/core/angles.hpp"
#include "coopnav/map/city_map.hpp"
#include "coopnav/map/itinerary.hpp"
#include "coopnav/map/stop_lines.hpp"
#include "map_test_util.hpp"

namespace coopnav::map::test
{
namespace
{

using core::Vec2;
using Rect = std::array<Vec2, 4>;

constexpr double kSampleStepM = 0.05;

Rect body(const Vec2 & c, double heading, const StopLineParams & p)
{
  const Vec2 t(std::cos(heading), std::sin(heading));
  const Vec2 n(-t.y(), t.x());
  const double hl = 0.5 * p.car_length_m;
  const double hw = 0.5 * p.car_width_m;
  return {c - hl * t - hw * n, c + hl * t - hw * n, c + hl * t + hw * n, c - hl * t + hw * n};
}

double cross(const Vec2 & a, const Vec2 & b) { return a.x() * b.y() - a.y() * b.x(); }

bool separated_on_edges_of(const Rect & a, const Rect & b)
{
  for (int i = 0; i < 4; ++i) {
    const Vec2 e = a[(i + 1) % 4] - a[i];
    bool all_out = true;
    for (const auto & q : b) {
      all_out = all_out && cross(e, q - a[i]) < 0.0;
    }
    if (all_out) {
      return true;
    }
  }
  return false;
}

double point_segment(const Vec2 & p, const Vec2 & a, const Vec2 & b)
{
  const Vec2 d = b - a;
  const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - p).norm();
}

/// Euclidean distance between two rectangles (0 if they overlap).
double distance(const Rect & a, const Rect & b)
{
  if (!separated_on_edges_of(a, b) && !separated_on_edges_of(b, a)) {
    return 0.0;
  }
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      d = std::min(d, point_segment(a[i], b[j], b[(j + 1) % 4]));
      d = std::min(d, point_segment(b[i], a[j], a[(j + 1) % 4]));
    }
  }
  return d;
}

/// The turn allowance, written again from its definition (stop_lines.hpp).
double allowance(const StopLineParams & p, double chord, double turn)
{
  turn = std::abs(turn);
  if (!p.off_tracking || turn < 1e-3) {
    return 0.0;
  }
  const double r = std::max(chord / (2.0 * std::sin(0.5 * turn)),
                            p.wheelbase_m / std::tan(p.max_steer_rad));
  return std::hypot(r, p.wheelbase_m) - r;
}

/// One path through a crossroad: a two-lane itinerary in -> out.
struct PathThrough
{
  std::uint32_t in;
  std::uint32_t out;
  Itinerary it;
  Itinerary::CrossroadPass pass;
  double allowance_m;
};

PathThrough path_through(const CityMap & city, std::uint32_t in, std::uint32_t out)
{
  const TopologicalGraph & tg = city.tg();
  Route r;
  r.nodes = {tg.edge(in).from, tg.edge(in).to, tg.edge(out).to};
  r.edges = {in, out};
  Itinerary it(city, r);
  const auto pass = it.crossroads().at(0);
  const double turn = core::angle_diff(it.heading_rad(pass.exit_s_m + 1e-6),
                                       it.heading_rad(pass.entry_s_m - 1e-6));
  const double a = allowance(city.stop_line_params(), pass.exit_s_m - pass.entry_s_m, turn);
  return {in, out, std::move(it), pass, a};
}

/// Smallest (distance - required margin) between `me` and the sampled sweep of `other` from
/// its stop line to its clearing point (< 0: too close).
double slack(const Rect & me, double my_heading, const PathThrough & other,
             const StopLineParams & p)
{
  const Itinerary & it = other.it;
  const double hl = 0.5 * p.car_length_m;
  const double w0 = other.pass.stop_s_m - hl;
  const double w1 = other.pass.clear_s_m + hl;
  std::vector<double> samples;
  for (double s = w0; s < w1; s += kSampleStepM) {
    samples.push_back(s);
  }
  samples.push_back(w1);
  for (const double v : it.arc_lengths()) {  // both headings at every vertex in the window
    if (v > w0 && v <= w1) {
      samples.push_back(v);
      samples.push_back(v - 1e-7);
    }
  }
  const Vec2 my_dir(std::cos(my_heading), std::sin(my_heading));
  double worst = std::numeric_limits<double>::infinity();
  for (const double s : samples) {
    const Vec2 c = it.position(s);
    if ((c - 0.5 * (me[0] + me[2])).norm() > 2.0 * std::hypot(hl, 0.5 * p.car_width_m) + 3.0) {
      continue;
    }
    const double h = it.heading_rad(s);
    const bool on_connector = s >= other.pass.entry_s_m && s < other.pass.exit_s_m;
    double margin = p.clearance_m + (on_connector ? other.allowance_m : 0.0);
    const double sin_angle = std::abs(cross(my_dir, Vec2(std::cos(h), std::sin(h))));
    if (!on_connector && sin_angle <= std::sin(core::deg_to_rad(10.0))) {
      margin = 0.0;  // a lane alongside: only overlap counts
    }
    worst = std::min(worst, distance(me, body(c, h, p)) - margin);
  }
  return worst;
}

struct Check
{
  std::vector<double> setbacks;  // per stop line at a crossroad [m]
  std::size_t stop_lines{0};
  std::size_t capped_stop{0};
  std::size_t capped_clear{0};
  std::size_t off_lane{0};  // body not on its own lane: not checked
  std::size_t checked_stop{0};
  std::size_t checked_clear{0};
  std::vector<std::string> far;  // stop lines set back > 15 m (or capped)
};

/// Every stop line and clearing point of every crossroad of `city`, against every other path.
Check check_city(const CityMap & city)
{
  const TopologicalGraph & tg = city.tg();
  const StopLineParams & p = city.stop_line_params();
  const double hl = 0.5 * p.car_length_m;
  Check out;
  for (std::uint32_t v = 0; v < tg.num_nodes(); ++v) {
    const TgNode & node = tg.node(v);
    if (!node.is_crossroad()) {
      continue;
    }
    std::vector<PathThrough> paths;
    for (const auto in : node.in_edges) {
      for (const auto o : node.out_edges) {
        paths.push_back(path_through(city, in, o));
      }
    }
    for (const auto in : node.in_edges) {
      const LaneCrossroadLimits & lim = city.crossroad_limits(in);
      ++out.stop_lines;
      out.setbacks.push_back(lim.stop_setback_m);
      if (lim.stop_setback_m > 15.0 || lim.stop_capped) {
        std::ostringstream s;
        s << "node " << v << " (osm " << node.osm_id << ") in-lane " << in << ": setback "
          << lim.stop_setback_m << " m" << (lim.stop_capped ? " CAPPED" : "") << ", lane "
          << tg.edge(in).lane_length_m << " m";
        out.far.push_back(s.str());
      }
      if (lim.stop_capped) {
        ++out.capped_stop;
        continue;
      }
      const PathThrough & mine = *std::find_if(paths.begin(), paths.end(),
                                               [&](const PathThrough & t) { return t.in == in; });
      EXPECT_NEAR(mine.pass.entry_s_m - mine.pass.stop_s_m, lim.stop_setback_m, 1e-9);
      // The standing car at the stop line, and 0.5, 1 and 2 m further back.
      for (const double back : {0.0, 0.5, 1.0, 2.0}) {
        const double c = mine.pass.stop_s_m - back - hl;
        if (c < mine.it.lanes().at(0).begin_s_m) {
          ++out.off_lane;
          break;
        }
        const double h = mine.it.heading_rad(c);
        const Rect me = body(mine.it.position(c), h, p);
        for (const PathThrough & other : paths) {
          if (other.in == in) {
            continue;
          }
          const double sl = slack(me, h, other, p);
          EXPECT_GE(sl, -1e-6) << city.source() << " node " << v << " in-lane " << in
                               << " stop line (setback " << lim.stop_setback_m << " m, + " << back
                               << " m) vs path " << other.in << " -> " << other.out;
        }
        ++out.checked_stop;
      }
    }
    for (const auto o : node.out_edges) {
      const LaneCrossroadLimits & lim = city.crossroad_limits(o);
      if (lim.clear_capped) {
        ++out.capped_clear;
        continue;
      }
      const PathThrough & mine = *std::find_if(paths.begin(), paths.end(),
                                               [&](const PathThrough & t) { return t.out == o; });
      EXPECT_NEAR(mine.pass.clear_s_m - mine.pass.exit_s_m, lim.clear_advance_m, 1e-9);
      for (const double ahead : {0.0, 0.5, 1.0, 2.0}) {
        const double c = mine.pass.clear_s_m + ahead + hl;
        if (c > mine.it.lanes().at(1).end_s_m) {
          ++out.off_lane;
          break;
        }
        const double h = mine.it.heading_rad(c);
        const Rect me = body(mine.it.position(c), h, p);
        for (const PathThrough & other : paths) {
          if (other.out == o) {
            continue;
          }
          const double sl = slack(me, h, other, p);
          EXPECT_GE(sl, -1e-6) << city.source() << " node " << v << " out-lane " << o
                               << " clearing point (advance " << lim.clear_advance_m << " m, + "
                               << ahead << " m) vs path " << other.in << " -> " << other.out;
        }
        ++out.checked_clear;
      }
    }
  }
  return out;
}

double percentile(std::vector<double> v, double q)
{
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

void report(const std::string & name, const Check & c)
{
  const auto set_back = std::count_if(c.setbacks.begin(), c.setbacks.end(),
                                      [](double s) { return s > 0.0; });
  std::cout << name << ": " << c.stop_lines << " stop lines, " << set_back
            << " set back (> 0), median " << percentile(c.setbacks, 0.5) << " m, p99 "
            << percentile(c.setbacks, 0.99) << " m, max " << percentile(c.setbacks, 1.0)
            << " m; capped: " << c.capped_stop << " stop lines, " << c.capped_clear
            << " clearing points; checked " << c.checked_stop << " stop / " << c.checked_clear
            << " clear bodies (" << c.off_lane << " off their lane, skipped)\n";
  for (const auto & f : c.far) {
    std::cout << "  far: " << f << "\n";
  }
}

/// A crossroad of two narrow two-way streets (2.5 m lanes): lane ends 2.5 m from the centre.
CityMap small_crossroad(const StopLineParams & params = {})
{
  StreetNetwork net;
  net.nodes = {{Vec2(0, 0), 1}, {Vec2(-60, 0), 2}, {Vec2(60, 0), 3}, {Vec2(0, 60), 4},
               {Vec2(0, -60), 5}};
  for (const std::uint32_t end : {1u, 2u, 3u, 4u}) {
    StreetSpec st;
    st.from = end;
    st.to = 0;
    st.centreline = {net.nodes[end].position, net.nodes[0].position};
    st.lane_width_m = 2.5;
    net.streets.push_back(st);
  }
  return build_city(net, "small crossroad", LocalProjection(), {}, params);
}

std::uint32_t lane(const CityMap & city, std::int64_t from_osm, std::int64_t to_osm)
{
  for (std::uint32_t e = 0; e < city.tg().num_edges(); ++e) {
    const TgEdge & edge = city.tg().edge(e);
    if (city.tg().node(edge.from).osm_id == from_osm && city.tg().node(edge.to).osm_id == to_osm) {
      return e;
    }
  }
  return kInvalidId;
}

TEST(MapStopLines, SmallCrossroadNaivePointIsInsideATurnTheStopLineIsNot)
{
  const CityMap city = small_crossroad();
  const StopLineParams & p = city.stop_line_params();
  // A comes from the west (osm 2) and waits; B comes from the north (osm 4) and turns right
  // into the west street: its front swings over the vertex at the end of the connector.
  const PathThrough a = path_through(city, lane(city, 2, 1), lane(city, 1, 3));
  const PathThrough b = path_through(city, lane(city, 4, 1), lane(city, 1, 2));
  const double hl = 0.5 * p.car_length_m;
  EXPECT_NEAR(a.pass.entry_s_m, 60.0 - 2.5, 1e-9);  // set back by the half street width

  const double naive_c = a.pass.entry_s_m - 1.0 - hl;
  const Rect naive = body(a.it.position(naive_c), a.it.heading_rad(naive_c), p);
  // B's body with its centre at the end of the connector, still on the connector's heading.
  const double bs = b.pass.exit_s_m - 1e-7;
  EXPECT_DOUBLE_EQ(distance(naive, body(b.it.position(bs), b.it.heading_rad(bs), p)), 0.0);
  EXPECT_LT(slack(naive, a.it.heading_rad(naive_c), b, p), -p.clearance_m);

  const double setback = a.pass.entry_s_m - a.pass.stop_s_m;
  EXPECT_GT(setback, 1.0);
  EXPECT_LT(setback, 5.0);
  EXPECT_FALSE(a.pass.limits_capped);
  const double c = a.pass.stop_s_m - hl;
  const Rect at_line = body(a.it.position(c), a.it.heading_rad(c), p);
  EXPECT_GE(slack(at_line, a.it.heading_rad(c), b, p), 0.0);
  // The line is tight: 10 cm closer to the crossroad the margin to some other path is broken.
  const double c2 = c + 0.1;
  const Rect closer = body(a.it.position(c2), a.it.heading_rad(c2), p);
  double tightest = std::numeric_limits<double>::infinity();
  for (const auto in : city.tg().node(a.pass.node).in_edges) {
    for (const auto o : city.tg().node(a.pass.node).out_edges) {
      if (in != a.in) {
        tightest =
          std::min(tightest, slack(closer, a.it.heading_rad(c2), path_through(city, in, o), p));
      }
    }
  }
  EXPECT_LT(tightest, 0.0);
  // Every other path too, and every clearing point.
  const Check check = check_city(city);
  report("small crossroad", check);
  EXPECT_EQ(check.capped_stop, 0u);
  EXPECT_EQ(check.capped_clear, 0u);
  EXPECT_EQ(check.off_lane, 0u);
}

TEST(MapStopLines, SmallCrossroadWithoutOffTrackingStillClearsTheSwing)
{
  StopLineParams exact;
  exact.off_tracking = false;
  const CityMap with = small_crossroad();
  const CityMap city = small_crossroad(exact);
  const std::uint32_t in = lane(city, 2, 1);
  // The naive point (1 m) is not enough even for the exact bodies; off-tracking adds more.
  EXPECT_GT(city.crossroad_limits(in).stop_setback_m, 1.0);
  EXPECT_LT(city.crossroad_limits(in).stop_setback_m,
            with.crossroad_limits(lane(with, 2, 1)).stop_setback_m);
  const Check check = check_city(city);
  report("small crossroad, exact bodies", check);
  EXPECT_EQ(check.capped_stop, 0u);
}

TEST(MapStopLines, TurnAllowanceIsTheOffTracking)
{
  const StopLineParams p;
  EXPECT_DOUBLE_EQ(turn_allowance_m(p, 7.0, 0.0), 0.0);
  const double r_min = p.wheelbase_m / std::tan(p.max_steer_rad);
  const double tightest = std::hypot(r_min, p.wheelbase_m) - r_min;
  EXPECT_NEAR(tightest, 0.70, 0.01);
  // A grid right turn (2.47 m chord, 90 deg) is tighter than the car can turn: capped.
  EXPECT_NEAR(turn_allowance_m(p, 2.47, core::kPi / 2), tightest, 1e-12);
  // A wide left turn (7.4 m chord: R = 5.2 m) off-tracks less; a slight bend far less.
  EXPECT_NEAR(turn_allowance_m(p, 7.42, core::kPi / 2), std::hypot(5.247, 2.5) - 5.247, 0.01);
  EXPECT_LT(turn_allowance_m(p, 7.0, core::deg_to_rad(15.0)), 0.15);
  EXPECT_DOUBLE_EQ(turn_allowance_m(p, 7.0, -core::kPi / 2),
                   turn_allowance_m(p, 7.0, core::kPi / 2));
}

TEST(MapStopLines, StraightThroughADegreeTwoNodeHasNoSetback)
{
  // One street cut in two where its width changes: the only other paths are the opposite
  // lane (alongside) and the U-turns.
  StreetNetwork net;
  net.nodes = {{Vec2(0, 0), 1}, {Vec2(-80, 0), 2}, {Vec2(80, 0), 3}};
  for (const std::uint32_t end : {1u, 2u}) {
    StreetSpec st;
    st.from = end;
    st.to = 0;
    st.centreline = {net.nodes[end].position, net.nodes[0].position};
    st.lane_width_m = end == 1 ? 3.5 : 3.0;
    net.streets.push_back(st);
  }
  StopLineParams no_u;
  no_u.include_u_turns = false;
  const CityMap city = build_city(net, "degree two", LocalProjection(), {}, no_u);
  ASSERT_TRUE(city.tg().node(0).is_crossroad());
  for (const auto e : city.tg().node(0).in_edges) {
    EXPECT_DOUBLE_EQ(city.crossroad_limits(e).stop_setback_m, 0.0);
  }
  for (const auto e : city.tg().node(0).out_edges) {
    EXPECT_DOUBLE_EQ(city.crossroad_limits(e).clear_advance_m, 0.0);
  }
}

TEST(MapStopLines, HandBuiltItineraryDefaultsToTheConnector)
{
  Itinerary::CrossroadPass pass;
  pass.entry_s_m = 45.0;
  pass.exit_s_m = 55.0;
  const Itinerary it =
    Itinerary::from_polyline({Vec2(0, 0), Vec2(100, 0)}, 3.5, {pass});
  EXPECT_DOUBLE_EQ(it.crossroads()[0].stop_s_m, 45.0);
  EXPECT_DOUBLE_EQ(it.crossroads()[0].clear_s_m, 55.0);
}

TEST(MapStopLines, GridCityEveryStopLineAndClearingPoint)
{
  const CityMap city = make_grid_city(GridParams{});
  const Check check = check_city(city);
  report("grid:3x3", check);
  EXPECT_EQ(check.capped_stop, 0u);
  EXPECT_EQ(check.capped_clear, 0u);
  EXPECT_GT(check.checked_stop, 0u);
  // The centre crossroad is symmetric: its four stop lines are set back the same, and so are
  // its four clearing points.
  const TgNode & centre = city.tg().node(4);
  ASSERT_EQ(centre.in_edges.size(), 4u);
  for (std::size_t i = 1; i < 4; ++i) {
    EXPECT_NEAR(city.crossroad_limits(centre.in_edges[i]).stop_setback_m,
                city.crossroad_limits(centre.in_edges[0]).stop_setback_m, 1e-6);
    EXPECT_NEAR(city.crossroad_limits(centre.out_edges[i]).clear_advance_m,
                city.crossroad_limits(centre.out_edges[0]).clear_advance_m, 1e-6);
  }
}

TEST(MapStopLines, KremsEveryStopLineAndClearingPoint)
{
  const std::string path = shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const CityMap city = load_city(path);
  const Check check = check_city(city);
  report("krems", check);
  {
    StopLineParams exact;
    exact.off_tracking = false;
    const CityMap plain = load_city(path, exact);
    const Check c = check_city(plain);
    report("krems, exact bodies (no off-tracking)", c);
  }
  EXPECT_EQ(check.stop_lines, city.report().stop_lines);
  EXPECT_EQ(check.capped_stop, city.report().stop_lines_capped);
  // Capping is the exception, not the rule (short lanes between close nodes, and carriageways
  // that meet at a few degrees and overlap for tens of metres): 25 of 841 on the polygon alone,
  // 47 since the stop lines hold for the lines cars drive too (StopLineParams::driven_lines).
  EXPECT_LT(check.capped_stop, check.stop_lines / 16);
  for (const double s : check.setbacks) {
    EXPECT_LE(s, city.stop_line_params().max_setback_m);
  }
}

}  // namespace
}  // namespace coopnav::map::test
