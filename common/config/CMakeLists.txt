set(CONFIG_DIR ${CMAKE_SOURCE_DIR}/deploy/config)
set(EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/embedded_config.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DDEFAULTS=${CONFIG_DIR}/default.yaml -DSCHEMA=${CONFIG_DIR}/schema.yaml
          -DOUT=${EMBEDDED} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${CONFIG_DIR}/default.yaml ${CONFIG_DIR}/schema.yaml ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding deploy/config defaults and schema")

add_library(coopnav_config STATIC src/config.cpp ${EMBEDDED})
add_library(coopnav::config ALIAS coopnav_config)
target_include_directories(coopnav_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coopnav_config PRIVATE yaml-cpp)

add_executable(coopnav-config tool/coopnav_config.cpp)
target_link_libraries(coopnav-config PRIVATE coopnav_config CLI11::CLI11)
