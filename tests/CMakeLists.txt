# GoogleTest suites, run through ctest, one binary per module. Benchmarks live in
# tools/benchmarks, not here.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(mechsearch_test_support STATIC support/mujoco_test.cc)
target_link_libraries(mechsearch_test_support PUBLIC mechsearch_models mujoco::mujoco GTest::gtest
                      PRIVATE mechsearch_warnings)

# mechsearch_test(NAME SOURCES... LIBS targets...): each test case is its own ctest entry
function(mechsearch_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE mechsearch_test_support ${ARG_LIBS} GTest::gtest_main opencv_imgproc
                        mechsearch_warnings)
  if(MECHSEARCH_PRECOMPILED_HEADERS)
    target_precompile_headers(${name} PRIVATE ${PROJECT_SOURCE_DIR}/cmake/precompiled.h <gtest/gtest.h>)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# the core libraries
mechsearch_test(base_test base/statistics_test.cc base/json_fields_test.cc base/child_process_test.cc base/json_read_test.cc
  base/folder_lock_test.cc base/io_test.cc base/worker_pool_test.cc base/text_test.cc
  LIBS mechsearch_base)
mechsearch_test(models_test
  models/procedural_test.cc
  models/mesh_test.cc
  models/mesh_import_test.cc
  models/decompose_test.cc
  models/grasp_quality_test.cc
  models/grasp_table_test.cc
  LIBS mechsearch_models)
mechsearch_test(sim_test
  sim/mjcf_test.cc
  sim/render_test.cc
  sim/heap_test.cc
  sim/heap_statistics_test.cc
  sim/heap_store_test.cc
  sim/wrench_rollout_test.cc
  sim/approach_check_test.cc
  sim/action_executor_test.cc
  LIBS mechsearch_sim mechsearch_perception)
mechsearch_test(perception_test perception/perception_test.cc
  LIBS mechsearch_evaluation mechsearch_perception)
mechsearch_test(policies_test
  policies/action_test.cc
  policies/execution_speedups_test.cc
  policies/suction_seal_test.cc
  policies/config_test.cc
  policies/search_test.cc
  policies/primitive_registry_test.cc
  policies/occluders_first_test.cc
  policies/seed_simulator_test.cc
  policies/quality_calibration_test.cc
  LIBS mechsearch_policies mechsearch_perception)

# mesh import in a child process per file, and the CLI's batch import under bad files
mechsearch_test(import_test
  models/isolated_import_test.cc
  tools/objects_import_test.cc
  LIBS mechsearch_models)
target_compile_definitions(import_test PRIVATE
  MECHSEARCH_IMPORT_WORKER="$<TARGET_FILE:mechsearch-import-worker>"
  MECHSEARCH_CLI="$<TARGET_FILE:mechsearch>")
add_dependencies(import_test mechsearch mechsearch-import-worker)

# the command line's --simulator flag and the slurm command, through the built program
# ... and what each writer guarantees after a second writer, a kill and a full disk
mechsearch_test(cli_test tools/cli_config_test.cc tools/cli_simulator_test.cc tools/cli_slurm_test.cc tools/writers_test.cc
  LIBS mechsearch_models)
target_compile_definitions(cli_test PRIVATE MECHSEARCH_CLI="$<TARGET_FILE:mechsearch>")
add_dependencies(cli_test mechsearch)

# a real single-node Slurm, brought up by the test (tests/slurm/local_slurm.sh, as root):
# the study as an array job, merged, and a task requeued mid-run
mechsearch_test(slurm_test slurm/slurm_test.cc LIBS mechsearch_cluster mechsearch_study mechsearch_models)
target_compile_definitions(slurm_test PRIVATE MECHSEARCH_CLI="$<TARGET_FILE:mechsearch>"
  MECHSEARCH_LOCAL_SLURM="${CMAKE_CURRENT_SOURCE_DIR}/slurm/local_slurm.sh")
add_dependencies(slurm_test mechsearch)

# the applications under tools/
mechsearch_test(tools_test
  tools/study_test.cc
  tools/report_test.cc
  tools/run_manifest_test.cc
  tools/dataset_test.cc
  tools/heap_stats_test.cc
  tools/grasp_tables_test.cc
  tools/hostile_files_test.cc
  tools/grasp_eval_test.cc
  tools/perception_eval_test.cc
  tools/physics_sweep_test.cc
  tools/scaling_test.cc
  tools/rollout_test.cc
  tools/slurm_scripts_test.cc
  LIBS mechsearch_cluster mechsearch_study mechsearch_evaluation mechsearch_report mechsearch_profile mechsearch_dataset mechsearch_policies)
# the report's test reads a committed study's trials (docs/study/*/trials.jsonl.zst)
target_compile_definitions(tools_test PRIVATE MECHSEARCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# the Bullet peer baseline, only when Bullet was found
if(TARGET mechsearch_peer_bullet)
  mechsearch_test(peer_test peer/bullet_heap_test.cc LIBS mechsearch_peer_bullet)
endif()

# the tree is clang-formatted (.clang-format at the root)
find_program(MECHSEARCH_CLANG_FORMAT NAMES clang-format clang-format-14)
add_test(NAME format_check COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${MECHSEARCH_CLANG_FORMAT} -DSRC=${PROJECT_SOURCE_DIR}
                                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
set_tests_properties(format_check PROPERTIES TIMEOUT 300)

# the installed package from a separate project: install, build examples/custom_policy on
# it, run it (tests/tools/example_project.cmake); ccache only when it is found
find_program(MECHSEARCH_CCACHE ccache)
if(NOT MECHSEARCH_CCACHE)
  set(MECHSEARCH_CCACHE "")
endif()
add_test(NAME example_custom_policy
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/example_custom_policy -DCONFIG=$<CONFIG>
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
                 -DLAUNCHER=${MECHSEARCH_CCACHE} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/example_project.cmake)
set_tests_properties(example_custom_policy PROPERTIES TIMEOUT 600 LABELS "example;package")
if(TARGET mechsearch_python)
  # the installed Python package imports from the prefix and runs an episode
  set_property(TEST example_custom_policy APPEND PROPERTY ENVIRONMENT
               "MECHSEARCH_TEST_PYTHON=${Python3_EXECUTABLE}"
               "MECHSEARCH_TEST_PYTHON_DIR=${MECHSEARCH_PYTHON_INSTALL_DIR}")

  # the Python package's tests (pytest), one ctest entry per file, on the build tree's package
  foreach(suite test_env test_core test_examples test_tools)
    add_test(NAME python_${suite}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/${suite}.py)
    set_tests_properties(python_${suite} PROPERTIES TIMEOUT 600 LABELS python ENVIRONMENT
      "PYTHONNOUSERSITE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;MECHSEARCH_EXAMPLES=${PROJECT_SOURCE_DIR}/examples/python;MECHSEARCH_CACHE=${CMAKE_CURRENT_BINARY_DIR}/python_cache_${suite};MECHSEARCH_CLI=$<TARGET_FILE:mechsearch>")
  endforeach()
endif()

# determinism across machines: the committed reference trials (tests/data/engine_reference)
# rerun here with two workers, every one identical action for action
add_test(NAME engine_reference
         COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:mechsearch>
                 -DREF=${CMAKE_CURRENT_SOURCE_DIR}/data/engine_reference
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/engine_reference
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/engine_reference.cmake)
set_tests_properties(engine_reference PROPERTIES TIMEOUT 600 LABELS determinism)

# configure refuses a MuJoCo other than the pinned one, and takes the pinned one by -DMUJOCO_ROOT
add_test(NAME mujoco_pin
         COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/mujoco_pin
                 -DPINNED_ROOT=${MUJOCO_FOUND_ROOT} -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/mujoco_pin.cmake)
set_tests_properties(mujoco_pin PROPERTIES TIMEOUT 120)
