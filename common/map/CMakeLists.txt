# coopnav_map: OSM / grid city -> Geometric Graph + Topological Graph, itineraries (thesis §5.1).
add_library(coopnav_map
  src/build_city.cpp
  src/driven_line.cpp
  src/geojson.cpp
  src/graphs.cpp
  src/itinerary.cpp
  src/load_city.cpp
  src/osm_reader.cpp
  src/polyline.cpp
  src/projection.cpp
  src/stop_lines.cpp)
add_library(coopnav::map ALIAS coopnav_map)
target_include_directories(coopnav_map
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# libosmium and nlohmann_json stay private: no public header includes them.
target_link_libraries(coopnav_map
  PUBLIC coopnav::core
  PRIVATE Osmium::Osmium nlohmann_json::nlohmann_json)

add_subdirectory(tool)
