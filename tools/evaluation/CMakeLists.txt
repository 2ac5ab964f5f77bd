# evaluation: grasp-eval (planned actions executed from saved heaps, success by quality)
# and perception-eval (COCO mask AP/AR, target recognition) on generated heaps.
mechsearch_add_library(evaluation src/grasp_eval.cc src/perception_eval.cc)
target_link_libraries(mechsearch_evaluation
  PUBLIC mechsearch_policies mechsearch_perception mechsearch_sim mechsearch_models opencv_core
  PRIVATE opencv_imgproc nlohmann_json::nlohmann_json Threads::Threads)
