coopnav_add_gtest(test_map
  SOURCES test_osm_import.cpp test_grid_city.cpp test_itinerary.cpp test_bad_input.cpp
          test_geojson.cpp test_build_city.cpp test_stop_lines.cpp
  # Osmium only to write .osm.gz / .osm.pbf copies of a shared map for the format test.
  LIBS coopnav::map Osmium::Osmium nlohmann_json::nlohmann_json)

# The tool, without any process around it: `coopnav-map info grid:3x3` must print the counts.
add_test(NAME map_tool_info_grid COMMAND coopnav-map info grid:3x3)
set_tests_properties(map_tool_info_grid PROPERTIES
  PASS_REGULAR_EXPRESSION "tg edges \\(lanes\\): 24\ncrossroads: 9\n")
add_test(NAME map_tool_route_grid COMMAND coopnav-map route grid:3x3 --from 0 --to 8)
set_tests_properties(map_tool_route_grid PROPERTIES PASS_REGULAR_EXPRESSION "cost: 400.0 m")
add_test(NAME map_tool_bad_file COMMAND coopnav-map info ${COOPNAV_TEST_RESOURCES_DIR}/maps/truncated.osm)
set_tests_properties(map_tool_bad_file PROPERTIES WILL_FAIL TRUE)
