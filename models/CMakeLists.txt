# models: object meshes, mass properties, procedural object set, mesh import and
# convex decomposition (CGAL), object-set files.
add_library(mechsearch_models
  src/io.cc
  src/mesh.cc
  src/object_model.cc
  src/object_set.cc
  src/procedural.cc
  src/statistics.cc
  src/decompose.cc
  src/mesh_import.cc
)
target_include_directories(mechsearch_models PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mechsearch_models
  PUBLIC Eigen3::Eigen
  PRIVATE mechsearch_warnings CGAL::CGAL assimp::assimp nlohmann_json::nlohmann_json Threads::Threads)
