# Tests mirror the libraries: tests/unit/<lib>/ for pure libraries, tests/middleware/ run
# once per backend and mixed, tests/process/ for real processes on loopback.
# TEST_RESOURCES_DIR: small files the tests ship. SHARED_MAPS_DIR: ../shared/maps when the
# checkout sits beside it (CI), else tests needing it report SKIPPED.
include(GoogleTest)
set(COOPNAV_TEST_RESOURCES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/resources)
set(COOPNAV_TEST_SUPPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/support)
get_filename_component(COOPNAV_SHARED_MAPS_DIR ${CMAKE_SOURCE_DIR}/../shared/maps ABSOLUTE)

# coopnav_add_gtest(NAME src... LIBS lib...): one gtest executable registered with CTest.
# Each TEST is its own CTest entry; one that skips prints "[  SKIPPED ]" and CTest reports them as skipped, not passed.
function(coopnav_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${COOPNAV_TEST_SUPPORT_DIR})
  target_compile_definitions(${name} PRIVATE
    TEST_RESOURCES_DIR="${COOPNAV_TEST_RESOURCES_DIR}"
    SHARED_MAPS_DIR="${COOPNAV_SHARED_MAPS_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" TIMEOUT 600)
endfunction()

function(coopnav_add_benchmark name)
  if(NOT COOPNAV_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_include_directories(${name} PRIVATE ${COOPNAV_TEST_SUPPORT_DIR})
  target_compile_definitions(${name} PRIVATE SHARED_MAPS_DIR="${COOPNAV_SHARED_MAPS_DIR}")
endfunction()

foreach(group unit benchmark)
  file(GLOB subdirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${group}/*)
  foreach(dir IN LISTS subdirs)
    get_filename_component(lib ${dir} NAME)
    if(EXISTS ${dir}/CMakeLists.txt AND NOT lib IN_LIST COOPNAV_SKIP)
      add_subdirectory(${dir})
    endif()
  endforeach()
endforeach()
foreach(dir support middleware process)
  if(COOPNAV_WITH_PROCESSES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
