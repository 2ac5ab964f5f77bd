# study: the batch study runner (every policy on the very same heaps over worker threads,
# one JSON line per trial, shards, resume) and the merge of shard folders.
mechsearch_add_library(study src/study.cc src/run_manifest.cc)
target_link_libraries(mechsearch_study
  PUBLIC mechsearch_policies mechsearch_sim mechsearch_models nlohmann_json::nlohmann_json
  PRIVATE mechsearch_perception Threads::Threads)
