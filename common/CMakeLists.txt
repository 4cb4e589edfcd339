# Libraries, lowest layer first. Each folder is one library (coopnav_<name>, alias
# coopnav::<name>) with include/coopnav/<name>/, src/ and its own CMakeLists.txt.
# Only middleware/ links a DDS vendor, only config/ links yaml-cpp.
set(COOPNAV_LIBRARIES
  core        # L0 ids, SE2 geometry, simulation clock            (Eigen)
  kinematics  # L1 car-like model and control bounds
  map         # L1 OSM / grid city -> GG and TG, itineraries      (libosmium)
  routing     # L2 A*, D* Lite over the TG
  tiji        # L2 Tiji and DL-Tiji trajectory generation
  conflict    # L3 conflict regions, non-return points, windows
  locality    # L2 tiles of the city as DDS partition names (who hears whom)
  traffic     # L1 latest states and routes of the others (wire types, no DDS)
  scenario    # L3 trips of a fleet (seeded), crossroad ownership partition
  priority    # L4 crossing order over k!, time slots
  platoon     # L2 l-psi leader-follower control
  sensing     # L2 simulated planar range sensor (ray casting against the ground truth)
  occupancy   # L3 OctoMap occupancy grid from scans, swept-footprint queries  (OctoMap)
  escape      # L3 OMPL kinodynamic escape
  config      # yaml-cpp -> validated configuration              (processes only)
  middleware  # typed pub/sub interface + Fast DDS / Cyclone DDS backends + faults
  runtime     # process support: CLI, logging, signals, summary
)
set(COOPNAV_PROCESS_LIBRARIES config middleware runtime)
set(COOPNAV_SKIP "" CACHE STRING "Libraries (and their tests) left out of this build, e.g. \"tiji;escape\"")
foreach(lib IN LISTS COOPNAV_LIBRARIES)
  if(lib IN_LIST COOPNAV_SKIP)
    continue()
  endif()
  if(NOT COOPNAV_WITH_PROCESSES AND lib IN_LIST COOPNAV_PROCESS_LIBRARIES)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
