// Import of the shared real OSM maps (ODbL, ../shared/maps): counts pinned, invariants hold.
#include <algorithm>
#include <filesystem>
#include <queue>
#include <set>

#include <gtest/gtest.h>
#include <osmium/io/any_input.hpp>
#include <osmium/io/any_output.hpp>

#include "coopnav/map/city_map.hpp"
#include "map_test_util.hpp"

namespace coopnav::map::test
{

void expect_invariants(const CityMap & city)
{
  const TopologicalGraph & tg = city.tg();
  const GeometricGraph & gg = city.gg();
  ASSERT_GT(tg.num_nodes(), 0u);
  for (std::uint32_t e = 0; e < tg.num_edges(); ++e) {
    const TgEdge & edge = tg.edge(e);
    // Every lane has a successor (a turn, or the U-turn of a dead end).
    EXPECT_FALSE(tg.node(edge.to).out_edges.empty()) << "lane " << e;
    ASSERT_EQ(edge.gg_nodes.size(), edge.gg_edges.size() + 1) << "lane " << e;
    for (std::size_t k = 0; k < edge.gg_edges.size(); ++k) {
      const GgEdge & ge = gg.edge(edge.gg_edges[k]);
      EXPECT_EQ(ge.from, edge.gg_nodes[k]);
      EXPECT_EQ(ge.to, edge.gg_nodes[k + 1]);
      EXPECT_EQ(ge.tg_edge, e);
      EXPECT_EQ(ge.kind, GgEdgeKind::Lane);
    }
    // The lane's last GG node continues with connectors into every out-lane of its end node.
    const GgNode & last = gg.node(edge.gg_nodes.back());
    EXPECT_EQ(last.out_edges.size(), tg.node(edge.to).out_edges.size()) << "lane " << e;
    // Routing cost is admissible for the straight-line heuristic.
    EXPECT_GE(edge.length_m + 1e-9, (tg.node(edge.to).position - tg.node(edge.from).position).norm());
    EXPECT_GT(edge.width_m, 0.0);
    for (const auto a : edge.adjacent) {
      const auto & back = tg.edge(a).adjacent;
      EXPECT_NE(std::find(back.begin(), back.end(), e), back.end()) << "asymmetric " << e << "-" << a;
      EXPECT_EQ(tg.edge(a).street, edge.street);
    }
    if (edge.has_reverse_lane()) {
      EXPECT_EQ(tg.edge(edge.reverse_lane).street, edge.street);
      EXPECT_NE(tg.edge(edge.reverse_lane).forward, edge.forward);
      EXPECT_EQ(tg.edge(edge.reverse_lane).from, edge.to);
    }
  }
  for (std::uint32_t id = 0; id < gg.num_edges(); ++id) {
    const GgEdge & ge = gg.edge(id);
    for (const auto a : ge.adjacent) {
      const auto & back = gg.edge(a).adjacent;
      EXPECT_NE(std::find(back.begin(), back.end(), id), back.end()) << "asymmetric gg " << id;
    }
    // Every GG edge has a successor: lanes continue, connectors lead into a lane.
    EXPECT_FALSE(gg.node(ge.to).out_edges.empty()) << "gg edge " << id;
    if (ge.kind == GgEdgeKind::Connector) {
      EXPECT_LT(ge.tg_node, tg.num_nodes());
      EXPECT_TRUE(ge.adjacent.empty());
    }
  }
  for (std::uint32_t v = 0; v < tg.num_nodes(); ++v) {
    const TgNode & n = tg.node(v);
    EXPECT_FALSE(n.in_edges.empty());
    EXPECT_FALSE(n.out_edges.empty());
    EXPECT_EQ(n.gg_connectors.size(), n.in_edges.size() * n.out_edges.size());
    if (n.is_dead_end()) {
      std::set<std::uint32_t> streets;
      for (const auto e : n.in_edges) {
        streets.insert(tg.edge(e).street);
      }
      EXPECT_EQ(streets.size(), 1u) << "dead end " << v;
    }
  }
  // Strongly connected: everything reachable from node 0 forwards and backwards.
  for (const bool forward : {true, false}) {
    std::vector<char> seen(tg.num_nodes(), 0);
    std::queue<std::uint32_t> q;
    q.push(0);
    seen[0] = 1;
    std::size_t count = 1;
    while (!q.empty()) {
      const auto u = q.front();
      q.pop();
      for (const auto e : forward ? tg.node(u).out_edges : tg.node(u).in_edges) {
        const auto w = forward ? tg.edge(e).to : tg.edge(e).from;
        if (!seen[w]) {
          seen[w] = 1;
          ++count;
          q.push(w);
        }
      }
    }
    EXPECT_EQ(count, tg.num_nodes()) << (forward ? "forward" : "backward");
  }
  const LoadReport & r = city.report();
  EXPECT_EQ(r.tg_nodes, tg.num_nodes());
  EXPECT_EQ(r.tg_edges, tg.num_edges());
  EXPECT_EQ(r.gg_nodes, gg.num_nodes());
  EXPECT_EQ(r.gg_edges, gg.num_edges());
  EXPECT_EQ(r.crossroads, tg.num_crossroads());
  EXPECT_EQ(r.dead_ends, tg.num_dead_ends());
  EXPECT_EQ(r.candidate_nodes, r.tg_nodes + r.dropped_nodes);
  EXPECT_EQ(r.candidate_lanes, r.tg_edges + r.dropped_lanes);
}

namespace
{

/// Pinned counts: a change here means the import changed; check why before updating.
struct Pinned
{
  const char * file;
  std::size_t osm_nodes, osm_ways, drivable_ways;
  std::size_t tg_nodes, tg_edges, crossroads, dead_ends, streets, gg_nodes, gg_edges;
  std::size_t dropped_nodes, dropped_lanes, dropped_parts, strong_components;
};

void PrintTo(const Pinned & p, std::ostream * os) { *os << p.file; }

class MapSharedOsm : public ::testing::TestWithParam<Pinned>
{
};

TEST_P(MapSharedOsm, ImportsWithPinnedCountsAndInvariants)
{
  const Pinned & p = GetParam();
  const std::string path = shared_map(p.file);
  if (path.empty()) {
    GTEST_SKIP() << "shared map " << p.file << " not found under " << SHARED_MAPS_DIR;
  }
  const CityMap city = load_city(path);
  const LoadReport & r = city.report();
  EXPECT_EQ(r.osm_nodes, p.osm_nodes);
  EXPECT_EQ(r.osm_ways, p.osm_ways);
  EXPECT_EQ(r.drivable_ways, p.drivable_ways);
  EXPECT_EQ(r.tg_nodes, p.tg_nodes);
  EXPECT_EQ(r.tg_edges, p.tg_edges);
  EXPECT_EQ(r.crossroads, p.crossroads);
  EXPECT_EQ(r.dead_ends, p.dead_ends);
  EXPECT_EQ(r.streets, p.streets);
  EXPECT_EQ(r.gg_nodes, p.gg_nodes);
  EXPECT_EQ(r.gg_edges, p.gg_edges);
  EXPECT_EQ(r.dropped_nodes, p.dropped_nodes);
  EXPECT_EQ(r.dropped_lanes, p.dropped_lanes);
  EXPECT_EQ(r.dropped_parts.size(), p.dropped_parts);
  EXPECT_EQ(r.strong_components, p.strong_components);
  // Plausible for a city extract: mostly crossroads, a lane graph a few times the node count.
  EXPECT_GT(r.crossroads, r.dead_ends);
  EXPECT_GT(r.tg_edges, r.tg_nodes);
  EXPECT_LT(r.dropped_nodes, r.tg_nodes);
  const BoundingBox & bb = city.bbox();
  EXPECT_LT((bb.max - bb.min).maxCoeff(), 20000.0);
  expect_invariants(city);
}

INSTANTIATE_TEST_SUITE_P(
  SharedMaps, MapSharedOsm,
  ::testing::Values(
    Pinned{"krems.osm", 2683, 570, 455, 434, 940, 335, 99, 563, 4247, 5660, 85, 168, 16, 30},
    Pinned{"west-oakland.osm", 446, 66, 19, 23, 54, 15, 8, 28, 214, 316, 10, 14, 6, 9},
    Pinned{"bautzen.osm", 781, 97, 54, 25, 63, 18, 7, 27, 307, 420, 11, 26, 2, 12}),
  [](const ::testing::TestParamInfo<Pinned> & info) {
    std::string name = info.param.file;
    name = name.substr(0, name.find('.'));
    std::replace(name.begin(), name.end(), '-', '_');
    return name;
  });

TEST(MapSharedOsmFormats, GzAndPbfGiveTheSameNetworkAsXml)
{
  const std::string path = shared_map("krems.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map krems.osm not found under " << SHARED_MAPS_DIR;
  }
  const CityMap xml = load_city(path);
  const std::filesystem::path dir = ::testing::TempDir();
  for (const char * ext : {".osm.gz", ".osm.pbf"}) {
    const std::string out = (dir / (std::string("coopnav_krems_copy") + ext)).string();
    std::filesystem::remove(out);
    {
      osmium::io::Reader reader(path);
      osmium::io::Writer writer(out, reader.header());
      while (osmium::memory::Buffer buffer = reader.read()) {
        writer(std::move(buffer));
      }
      writer.close();
      reader.close();
    }
    const CityMap copy = load_city(out);
    EXPECT_EQ(copy.report().tg_nodes, xml.report().tg_nodes) << ext;
    EXPECT_EQ(copy.report().tg_edges, xml.report().tg_edges) << ext;
    EXPECT_EQ(copy.report().gg_edges, xml.report().gg_edges) << ext;
    EXPECT_NEAR(copy.report().lane_length_m, xml.report().lane_length_m, 1e-3) << ext;
    std::filesystem::remove(out);
  }
}

TEST(MapSharedOsmDeterminism, SameFileSameIdsAndGeometry)
{
  const std::string path = shared_map("west-oakland.osm");
  if (path.empty()) {
    GTEST_SKIP() << "shared map west-oakland.osm not found under " << SHARED_MAPS_DIR;
  }
  const CityMap a = load_city(path);
  const CityMap b = load_city(path);
  ASSERT_EQ(a.gg().num_nodes(), b.gg().num_nodes());
  for (std::uint32_t i = 0; i < a.gg().num_nodes(); ++i) {
    EXPECT_EQ(a.gg().node(i).position, b.gg().node(i).position);
  }
  for (std::uint32_t e = 0; e < a.tg().num_edges(); ++e) {
    EXPECT_EQ(a.tg().edge(e).from, b.tg().edge(e).from);
    EXPECT_EQ(a.tg().edge(e).to, b.tg().edge(e).to);
  }
}

}  // namespace
}  // namespace coopnav::map::test
