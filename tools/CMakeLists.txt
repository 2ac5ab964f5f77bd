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
)
target_link_libraries(mechsearch PRIVATE mechsearch_policies mechsearch_sim mechsearch_perception mechsearch_models
                      CLI11::CLI11 nlohmann_json::nlohmann_json mechsearch_warnings)
install(TARGETS mechsearch)
