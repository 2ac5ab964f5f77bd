# tools: the mechsearch command line (thin: the work is done in the libraries).
add_executable(mechsearch
  mechsearch/main.cc
  mechsearch/common.cc
  mechsearch/objects_cmd.cc
  mechsearch/heap_cmd.cc
  mechsearch/benchmark_cmd.cc
  mechsearch/grasp_eval_cmd.cc
  mechsearch/dataset_cmd.cc
  mechsearch/perception_cmd.cc
  mechsearch/bench_cmd.cc
  mechsearch/rollout_cmd.cc
  mechsearch/report_cmd.cc
  mechsearch/profile_cmd.cc
  mechsearch/physics_sweep_cmd.cc
)
# the commit the binary was built from, refreshed at every build (bench records it)
add_custom_target(mechsearch_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/mechsearch_version.h
          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/mechsearch_version.h
  COMMENT "git commit into mechsearch_version.h")
add_dependencies(mechsearch mechsearch_version)
target_include_directories(mechsearch PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(mechsearch PRIVATE mechsearch_policies mechsearch_sim mechsearch_perception mechsearch_models
                      CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgproc opencv_videoio mechsearch_warnings)
install(TARGETS mechsearch)
# the Bullet peer baseline (mechsearch peer), only when Bullet was found
if(TARGET mechsearch_peer_bullet)
  target_sources(mechsearch PRIVATE mechsearch/peer_cmd.cc)
  target_link_libraries(mechsearch PRIVATE mechsearch_peer_bullet)
  target_compile_definitions(mechsearch PRIVATE MECHSEARCH_HAVE_BULLET)
endif()

if(MECHSEARCH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
