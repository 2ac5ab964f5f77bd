# mechsearch_add_library(NAME SOURCES...): the static library mechsearch_NAME (alias
# mechsearch::NAME) with its public headers in include/, installed and exported.
function(mechsearch_add_library name)
  set(target mechsearch_${name})
  add_library(${target} ${ARGN})
  add_library(mechsearch::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${target} PRIVATE mechsearch_warnings)
  if(MECHSEARCH_PRECOMPILED_HEADERS)
    target_precompile_headers(${target} PRIVATE ${PROJECT_SOURCE_DIR}/cmake/precompiled.h)
  endif()
  install(TARGETS ${target} EXPORT mechsearchTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
