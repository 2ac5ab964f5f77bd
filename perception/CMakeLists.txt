# perception: depth utilities (segmentation and target recognition arrive with issue 5).
add_library(mechsearch_perception src/depth.cc src/segmentation.cc src/recognition.cc src/sensor_noise.cc
            src/target_views.cc src/evaluation.cc)
target_include_directories(mechsearch_perception PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mechsearch_perception
  PUBLIC mechsearch_sim opencv_core Eigen3::Eigen
  PRIVATE mechsearch_warnings opencv_imgproc nlohmann_json::nlohmann_json Threads::Threads)
