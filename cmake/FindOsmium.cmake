# Debian's libosmium2-dev ships headers but no CMake config, so this module finds the
# header-only library and the compression/XML libraries its readers need (.osm, .osm.gz,
# .osm.bz2, .osm.pbf). Provides the imported target Osmium::Osmium.
find_path(Osmium_INCLUDE_DIR osmium/osm.hpp)
find_path(Protozero_INCLUDE_DIR protozero/pbf_reader.hpp)
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)
find_package(EXPAT REQUIRED)
find_package(Threads REQUIRED)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Osmium REQUIRED_VARS Osmium_INCLUDE_DIR Protozero_INCLUDE_DIR)
if(Osmium_FOUND AND NOT TARGET Osmium::Osmium)
  add_library(Osmium::Osmium INTERFACE IMPORTED)
  set_target_properties(Osmium::Osmium PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${Osmium_INCLUDE_DIR};${Protozero_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "ZLIB::ZLIB;BZip2::BZip2;EXPAT::EXPAT;Threads::Threads")
endif()
