# profile: the per-phase cost of heap generation and of a rollout, with MuJoCo's timers.
mechsearch_add_library(profile src/profile.cc)
target_link_libraries(mechsearch_profile
  PUBLIC mechsearch_policies mechsearch_sim mechsearch_models nlohmann_json::nlohmann_json
  PRIVATE mechsearch_perception)
