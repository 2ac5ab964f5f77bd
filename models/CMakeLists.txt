# models: object meshes, mass properties, procedural object set, mesh import and
# convex decomposition (CGAL), object-set files.
mechsearch_add_library(models
  src/mesh.cc
  src/object_model.cc
  src/object_set.cc
  src/procedural.cc
  src/decompose.cc
  src/mesh_cut.cc
  src/mesh_import.cc
  src/isolated_import.cc
  src/import_batch.cc
  src/nnls.cc
  src/grasp_quality.cc
  src/grasp_table.cc
)
target_link_libraries(mechsearch_models
  PUBLIC mechsearch_base Eigen3::Eigen
  PRIVATE CGAL::CGAL assimp::assimp nlohmann_json::nlohmann_json Threads::Threads)
