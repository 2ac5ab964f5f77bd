# base: the small utilities every module shares (seeded random streams, atomic file
# writes, child processes under limits, the worker pool, statistics, the code version). Depends on nothing
# of ours.
mechsearch_add_library(base
  src/child_process.cc
  src/folder_lock.cc
  src/io.cc
  src/json_fields.cc
  src/json_read.cc
  src/statistics.cc
  src/text.cc
  src/version.cc
  src/worker_pool.cc
)
# the commit the library was built from, refreshed at every build (run manifests record it)
add_custom_target(mechsearch_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/mechsearch_version.h -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/mechsearch_version.h
  COMMENT "git commit into mechsearch_version.h")
add_dependencies(mechsearch_base mechsearch_version)
target_include_directories(mechsearch_base PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(mechsearch_base PUBLIC nlohmann_json::nlohmann_json PRIVATE Threads::Threads)
