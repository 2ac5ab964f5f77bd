# microbenchmarks (Google Benchmark), apart from the tests: build/tools/benchmarks/hot_paths_benchmark
add_executable(hot_paths_benchmark hot_paths_benchmark.cc)
target_link_libraries(hot_paths_benchmark PRIVATE mechsearch_policies mechsearch_sim mechsearch_models benchmark::benchmark
                      opencv_core mechsearch_warnings)
