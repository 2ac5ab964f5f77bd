# peer/bullet: the heap drop protocol on Bullet 3.24, a baseline for MuJoCo (issue 7).
# Built only when Bullet is found (see the top-level CMakeLists.txt).
add_library(mechsearch_peer_bullet src/bullet_heap.cc)
target_include_directories(mechsearch_peer_bullet PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mechsearch_peer_bullet
  PUBLIC mechsearch_sim mechsearch_models Eigen3::Eigen
  PRIVATE PkgConfig::BULLET mechsearch_warnings)
