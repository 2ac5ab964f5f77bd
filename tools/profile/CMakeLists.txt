# profile: the per-phase cost of heap generation and of a rollout, with MuJoCo's timers, and
# the scaling of heap generation and rendering with heap size and hulls per object.
mechsearch_add_library(profile src/profile.cc src/scaling.cc)
target_link_libraries(mechsearch_profile
  PUBLIC mechsearch_policies mechsearch_sim mechsearch_models nlohmann_json::nlohmann_json
    opencv_core
  PRIVATE mechsearch_perception mechsearch_report)
