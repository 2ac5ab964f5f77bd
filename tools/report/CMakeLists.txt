# report: the study's report (Tables I and II, failure modes, the seed's numbers beside ours,
# the findings decided by intervals), the comparison of two runs on shared heaps
# and its plots (OpenCV line plots).
mechsearch_add_library(report src/report.cc src/page.cc src/findings.cc src/figures.cc src/side_by_side.cc
  src/compare.cc src/plot.cc)
target_link_libraries(mechsearch_report
  PUBLIC mechsearch_policies mechsearch_study opencv_core nlohmann_json::nlohmann_json
  PRIVATE mechsearch_sim opencv_imgproc)
