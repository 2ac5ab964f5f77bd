# perception: depth utilities, depth-only segmentation, target recognition, sensor noise.
mechsearch_add_library(perception
  src/config_json.cc
  src/depth.cc
  src/segmentation.cc
  src/recognition.cc
  src/sensor_noise.cc
  src/target_views.cc
)
target_link_libraries(mechsearch_perception
  PUBLIC mechsearch_sim opencv_core Eigen3::Eigen
  PRIVATE opencv_imgproc nlohmann_json::nlohmann_json Threads::Threads)
