# The wire contract, compiled three ways at build time (nothing generated is committed):
#   coopnav_wire            vendor-neutral C++ structs (coopnav::wire), for every layer
#   coopnav_idl_fastdds     fastddsgen classes + neutral<->Fast converters, linked only by the Fast backend
#   coopnav_idl_cyclonedds  idlc C types + neutral<->Cyclone converters, linked only by the Cyclone backend
# Both generators name their header coopnav.h, so each vendor's output has its own folder.
set(IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/coopnav.idl)
set(GEN ${CMAKE_CURRENT_BINARY_DIR})

add_custom_command(
  OUTPUT ${GEN}/wire/coopnav/wire/messages.hpp ${GEN}/wire/coopnav/wire/testing.hpp
         ${GEN}/fastdds/coopnav_wire_fastdds.hpp
         ${GEN}/cyclonedds/coopnav_wire_cyclonedds.hpp
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_wire.py ${IDL_FILE} ${GEN}
  DEPENDS ${IDL_FILE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_wire.py
  COMMENT "gen_wire: neutral wire types and converters from coopnav.idl")
add_custom_target(coopnav_wire_gen DEPENDS ${GEN}/wire/coopnav/wire/messages.hpp)
add_library(coopnav_wire INTERFACE)
add_library(coopnav::wire ALIAS coopnav_wire)
target_include_directories(coopnav_wire INTERFACE ${GEN}/wire)
add_dependencies(coopnav_wire coopnav_wire_gen)

# Fast DDS: XCDR1 only; never -typeobject (Cyclone then rejects Fast's discovery data).
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(FAST_OUT ${GEN}/fastdds)
add_custom_command(
  OUTPUT ${FAST_OUT}/coopnav.h ${FAST_OUT}/coopnav.cxx
         ${FAST_OUT}/coopnavPubSubTypes.h ${FAST_OUT}/coopnavPubSubTypes.cxx
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FAST_OUT}
  COMMAND ${FASTDDSGEN} -replace -d ${FAST_OUT} ${IDL_FILE} > ${FAST_OUT}/fastddsgen.log
  DEPENDS ${IDL_FILE}
  COMMENT "fastddsgen coopnav.idl")
add_library(coopnav_idl_fastdds STATIC
  ${FAST_OUT}/coopnav.cxx ${FAST_OUT}/coopnavPubSubTypes.cxx ${FAST_OUT}/coopnav_wire_fastdds.hpp)
target_include_directories(coopnav_idl_fastdds PUBLIC ${FAST_OUT})
target_link_libraries(coopnav_idl_fastdds PUBLIC coopnav_wire fastrtps fastcdr)
target_compile_options(coopnav_idl_fastdds PRIVATE -w)  # generated code

find_program(IDLC idlc REQUIRED)
set(CYC_OUT ${GEN}/cyclonedds)
add_custom_command(
  OUTPUT ${CYC_OUT}/coopnav.h ${CYC_OUT}/coopnav.c
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CYC_OUT}
  COMMAND ${IDLC} -x final -o ${CYC_OUT} ${IDL_FILE}
  DEPENDS ${IDL_FILE}
  COMMENT "idlc coopnav.idl")
add_library(coopnav_idl_cyclonedds STATIC ${CYC_OUT}/coopnav.c ${CYC_OUT}/coopnav_wire_cyclonedds.hpp)
target_include_directories(coopnav_idl_cyclonedds PUBLIC ${CYC_OUT})
target_link_libraries(coopnav_idl_cyclonedds PUBLIC coopnav_wire CycloneDDS::ddsc)
target_compile_options(coopnav_idl_cyclonedds PRIVATE -w)
