# cluster: Slurm batch scripts for sharded studies and datasets (an array job of shards, a
# dependent job that joins them), their submission, and their status from the shard folders.
mechsearch_add_library(cluster src/slurm.cc)
target_link_libraries(mechsearch_cluster
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE mechsearch_study mechsearch_dataset mechsearch_base)
