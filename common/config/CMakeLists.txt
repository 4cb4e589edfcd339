set(CONFIG_DIR ${PROJECT_SOURCE_DIR}/deploy/config)
set(EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp)
coopnav_embed_files(${EMBEDDED} NAMESPACE coopnav::config
  ENTRIES kEmbeddedDefaults=${CONFIG_DIR}/default.yaml kEmbeddedSchema=${CONFIG_DIR}/schema.yaml)

add_library(coopnav_config STATIC src/config.cpp ${EMBEDDED})
add_library(coopnav::config ALIAS coopnav_config)
target_include_directories(coopnav_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_config PRIVATE yaml-cpp)

add_executable(coopnav-config tool/coopnav_config.cpp)
target_link_libraries(coopnav-config PRIVATE coopnav_config CLI11::CLI11 nlohmann_json::nlohmann_json)
