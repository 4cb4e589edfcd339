# coopnav_embed_files(OUT NAMESPACE ns ENTRIES kName=path ...): generates OUT at build time.
function(coopnav_embed_files out)
  cmake_parse_arguments(ARG "" "NAMESPACE" "ENTRIES" ${ARGN})
  set(deps)
  foreach(entry IN LISTS ARG_ENTRIES)
    string(REPLACE "=" ";" parts "${entry}")
    list(GET parts 1 path)
    list(APPEND deps ${path})
  endforeach()
  string(REPLACE ";" "\\;" entries "${ARG_ENTRIES}")
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} -DNAMESPACE=${ARG_NAMESPACE} "-DENTRIES=${entries}"
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${deps} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "Embedding ${ARG_ENTRIES}")
endfunction()
