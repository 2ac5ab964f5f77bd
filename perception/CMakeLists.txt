# perception: depth utilities (segmentation and target recognition arrive with issue 5).
add_library(mechsearch_perception src/depth.cc)
target_include_directories(mechsearch_perception PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mechsearch_perception
  PUBLIC mechsearch_sim opencv_core Eigen3::Eigen
  PRIVATE mechsearch_warnings)
