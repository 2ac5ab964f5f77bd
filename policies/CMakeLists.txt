# policies: the observation a policy sees, the three action planners (each in
# planners/), and the search policies that choose among them.
add_library(mechsearch_policies
  src/observation.cc
  src/oracle.cc
  evaluation/grasp_eval.cc
  evaluation/profile.cc
  src/planner_common.cc
  planners/suction_planner.cc
  planners/jaw_planner.cc
  planners/push_planner.cc
  search/select_action.cc
  search/registry.cc
  search/random_search.cc
  search/preempted_random_search.cc
  search/largest_first_search.cc
  search/search_trial.cc
  search/search_bench.cc
  report/plot.cc
  report/search_report.cc
)
target_include_directories(mechsearch_policies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mechsearch_policies
  PUBLIC mechsearch_sim mechsearch_perception opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE mechsearch_warnings mechsearch_models opencv_imgproc)
