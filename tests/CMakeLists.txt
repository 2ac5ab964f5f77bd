# GoogleTest suites, run through ctest. Benchmarks live in tools/benchmarks, not here.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(mechsearch_test_support STATIC support/mujoco_test.cc)
target_link_libraries(mechsearch_test_support PUBLIC mechsearch_models mujoco::mujoco GTest::gtest
                      PRIVATE mechsearch_warnings)

# one binary per module; each test case is its own ctest entry
function(mechsearch_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mechsearch_test_support mechsearch_perception mechsearch_sim
                        mechsearch_models GTest::gtest_main opencv_imgproc mechsearch_warnings)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

mechsearch_test(perception_test perception/perception_test.cc)

mechsearch_test(models_test
  models/procedural_test.cc
  models/mesh_test.cc
  models/statistics_test.cc
  models/mesh_import_test.cc
  models/decompose_test.cc)
mechsearch_test(sim_test
  sim/mjcf_test.cc
  sim/render_test.cc
  sim/heap_test.cc
  sim/dataset_test.cc)
mechsearch_test(policies_test
  policies/action_test.cc
  policies/search_test.cc
  policies/report_test.cc)
target_link_libraries(policies_test PRIVATE mechsearch_policies)

# the Bullet peer baseline, only when Bullet was found
if(TARGET mechsearch_peer_bullet)
  mechsearch_test(peer_test peer/bullet_heap_test.cc)
  target_link_libraries(peer_test PRIVATE mechsearch_peer_bullet)
endif()
