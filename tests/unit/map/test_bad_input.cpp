// Bad input: each failure is a MapError naming the file and the cause.
#include <string>

#include <gtest/gtest.h>

#include "coopnav/map/city_map.hpp"

namespace coopnav::map::test
{
namespace
{

std::string resource(const std::string & name)
{
  return std::string(TEST_RESOURCES_DIR) + "/maps/" + name;
}

void expect_map_error(const std::string & spec, const std::string & cause)
{
  try {
    load_city(spec);
    ADD_FAILURE() << spec << ": no MapError";
  } catch (const MapError & e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(spec), std::string::npos) << "file not named: " << what;
    EXPECT_NE(what.find(cause), std::string::npos) << "cause '" << cause << "' missing: " << what;
  } catch (const std::exception & e) {
    ADD_FAILURE() << spec << ": not a MapError: " << e.what();
  }
}

TEST(MapBadInput, MissingFile) { expect_map_error(resource("does_not_exist.osm"), "file not found"); }

TEST(MapBadInput, TruncatedXml)
{
  expect_map_error(resource("truncated.osm"), "XML parsing error");
}

TEST(MapBadInput, NoDrivableRoads)
{
  expect_map_error(resource("no_roads.osm"), "no car-drivable roads");
}

TEST(MapBadInput, NonOsmXml) { expect_map_error(resource("not_osm.osm"), "Unknown top-level element"); }

TEST(MapBadInput, NonOsmFileFormat)
{
  expect_map_error(resource("not_osm.csv"), "Could not detect file format");
}

TEST(MapBadInput, DirectoryAndEmptySpec)
{
  expect_map_error(resource(""), "is a directory");
  EXPECT_THROW(load_city(""), MapError);
}

TEST(MapBadInput, OneWayOnlyNetworkHasNothingStronglyConnected)
{
  StreetNetwork net;
  net.nodes = {{core::Vec2(0, 0), 0}, {core::Vec2(50, 0), 0}};
  StreetSpec st;
  st.from = 0;
  st.to = 1;
  st.centreline = {net.nodes[0].position, net.nodes[1].position};
  st.backward_lanes = 0;
  net.streets.push_back(st);
  try {
    build_city(net, "hand-made", LocalProjection());
    ADD_FAILURE() << "no MapError";
  } catch (const MapError & e) {
    EXPECT_NE(std::string(e.what()).find("hand-made: no strongly connected"), std::string::npos)
      << e.what();
  }
}

}  // namespace
}  // namespace coopnav::map::test
