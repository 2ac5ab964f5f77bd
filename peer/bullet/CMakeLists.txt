# peer/bullet: the heap drop protocol on Bullet 3.24, a baseline for MuJoCo (issue 7).
# Built only when Bullet is found (see the top-level CMakeLists.txt).
mechsearch_add_library(peer_bullet src/bullet_heap.cc)
target_link_libraries(mechsearch_peer_bullet
  PUBLIC mechsearch_sim mechsearch_models Eigen3::Eigen
  PRIVATE PkgConfig::BULLET)
