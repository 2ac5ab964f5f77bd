# dataset: synthetic RGB-D datasets (COCO and BOP layouts) rendered from generated heaps,
# with shards, resume, verify and merge. src/dataset_internal.h: what the files share.
mechsearch_add_library(dataset
  src/files.cc
  src/render.cc
  src/annotations.cc
  src/coco_rle.cc
  src/verify.cc
  src/merge.cc
)
target_link_libraries(mechsearch_dataset
  PUBLIC mechsearch_sim mechsearch_models nlohmann_json::nlohmann_json
  PRIVATE opencv_imgcodecs opencv_imgproc Threads::Threads)
