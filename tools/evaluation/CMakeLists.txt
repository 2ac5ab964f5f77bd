# evaluation: grasp-eval (planned actions executed from saved heaps, success by quality), the
# grasp tables of an object set and their coverage, heap statistics (occlusion, support, drift,
# walls, height, a montage of previews) and perception-eval (COCO mask AP/AR, target
# recognition) on generated heaps, physics-sweep, and one trial shown action by action (rollout).
mechsearch_add_library(evaluation src/grasp_eval.cc src/grasp_tables.cc src/heap_stats.cc
  src/perception_eval.cc src/perception_figures.cc src/physics_sweep.cc src/rollout.cc)
target_link_libraries(mechsearch_evaluation
  PUBLIC mechsearch_policies mechsearch_perception mechsearch_sim mechsearch_models opencv_core
  PRIVATE mechsearch_study opencv_imgproc opencv_videoio nlohmann_json::nlohmann_json
    Threads::Threads)
