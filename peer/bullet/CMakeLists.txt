# peer/bullet: the heap drop protocol on Bullet 3.24, a baseline for MuJoCo (issue 7).
# Built only when Bullet is found (see the top-level CMakeLists.txt). peer_comparison.h: both
# engines on the same heaps (`mechsearch peer`).
mechsearch_add_library(peer_bullet src/bullet_heap.cc src/peer_comparison.cc)
target_link_libraries(mechsearch_peer_bullet
  PUBLIC mechsearch_sim mechsearch_models Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::BULLET)
