# policies: the observation a policy sees, the action planners (each in planners/: the
# three image planners and the seed simulator's full-state grasp planners),
# the search policies that choose among them and the trial they run (search/).
mechsearch_add_library(policies
  src/config_json.cc
  src/observation.cc
  src/oracle.cc
  src/planner_common.cc
  src/grasp_table_store.cc
  src/quality_calibration.cc
  planners/suction_planner.cc
  planners/jaw_planner.cc
  planners/push_planner.cc
  planners/full_state_grasp_planner.cc
  planners/primitive_registry.cc
  search/select_action.cc
  search/registry.cc
  search/random_search.cc
  search/preempted_random_search.cc
  search/largest_first_search.cc
  search/largest_first_memory_search.cc
  search/occluders_first_search.cc
  search/search_trial.cc
)
target_link_libraries(mechsearch_policies
  PUBLIC mechsearch_sim mechsearch_models mechsearch_perception opencv_core Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE opencv_imgproc)
