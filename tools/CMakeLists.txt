# tools: the applications built on the core libraries, each its own library, and the
# mechsearch command line over them (thin: the work is done in the libraries).
add_subdirectory(study)
add_subdirectory(report)
add_subdirectory(evaluation)
add_subdirectory(profile)
add_subdirectory(dataset)
add_subdirectory(cluster)

# the CLI: one file per command group in cli/; the binary is build/tools/mechsearch
add_executable(mechsearch
  cli/main.cc
  cli/common.cc
  cli/config_cmd.cc
  cli/objects_cmd.cc
  cli/heap_cmd.cc
  cli/study_cmd.cc
  cli/rollout_cmd.cc
  cli/grasp_eval_cmd.cc
  cli/perception_cmd.cc
  cli/dataset_cmd.cc
  cli/profile_cmd.cc
  cli/scaling_cmd.cc
  cli/physics_sweep_cmd.cc
  cli/slurm_cmd.cc
)
target_link_libraries(mechsearch PRIVATE mechsearch_cluster mechsearch_study mechsearch_report mechsearch_evaluation mechsearch_profile
                      mechsearch_dataset mechsearch_policies mechsearch_sim mechsearch_perception mechsearch_models
                      mechsearch_base CLI11::CLI11 nlohmann_json::nlohmann_json opencv_imgproc opencv_videoio
                      mechsearch_warnings)
if(MECHSEARCH_PRECOMPILED_HEADERS)
  target_precompile_headers(mechsearch PRIVATE ${PROJECT_SOURCE_DIR}/cmake/precompiled.h <CLI/CLI.hpp>)
endif()
# the worker that imports one mesh in its own process, beside the CLI (it is found there)
add_executable(mechsearch-import-worker import_worker/main.cc)
target_link_libraries(mechsearch-import-worker PRIVATE mechsearch_models mechsearch_warnings)
add_dependencies(mechsearch mechsearch-import-worker)
install(TARGETS mechsearch mechsearch-import-worker)
# the Bullet peer baseline (mechsearch peer), only when Bullet was found
if(TARGET mechsearch_peer_bullet)
  target_sources(mechsearch PRIVATE cli/peer_cmd.cc)
  target_link_libraries(mechsearch PRIVATE mechsearch_peer_bullet)
  target_compile_definitions(mechsearch PRIVATE MECHSEARCH_HAVE_BULLET)
endif()

# microbenchmarks (Google Benchmark), only when it is installed
if(MECHSEARCH_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(benchmarks)
  else()
    message(STATUS "Google Benchmark not found: tools/benchmarks is not built")
  endif()
endif()
