# The package as a separate project sees it (ctest example_custom_policy): installs the main
# build into a fresh prefix under WORK, configures and builds examples/custom_policy against
# it, makes a small object set with the installed CLI and runs the example on it. Any failed
# step fails the test. Nothing outside WORK is written (the object cache included).
#   cmake -DBUILD=<main build> -DSRC=<source tree> -DWORK=<scratch folder in the build>
#         [-DCONFIG=<build type>] [-DGENERATOR=...] [-DCXX=<compiler>] [-DLAUNCHER=<ccache>]
#         -P example_project.cmake
foreach(required BUILD SRC WORK)
  if(NOT ${required})
    message(FATAL_ERROR "example_project.cmake: -D${required}=... is required")
  endif()
endforeach()

# runs one step, echoing its command, and stops at the first failure
function(run_step name)
  string(JOIN " " shown ${ARGN})
  message(STATUS "${name}: ${shown}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed (${rc}): ${shown}")
  endif()
endfunction()

# a fresh scratch folder each run
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(prefix ${WORK}/prefix)

# the package, installed as a user would
set(install ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix})
if(CONFIG)
  list(APPEND install --config ${CONFIG})
endif()
run_step(install ${install})

# the example, with the main build's generator, compiler and build type
set(configure ${CMAKE_COMMAND} -S ${SRC}/examples/custom_policy -B ${WORK}/build
    -DCMAKE_PREFIX_PATH=${prefix})
if(GENERATOR)
  list(APPEND configure -G ${GENERATOR})
endif()
if(CXX)
  list(APPEND configure -DCMAKE_CXX_COMPILER=${CXX})
endif()
if(CONFIG)
  list(APPEND configure -DCMAKE_BUILD_TYPE=${CONFIG})
endif()
if(LAUNCHER)
  list(APPEND configure -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run_step(configure ${configure})
run_step(build ${CMAKE_COMMAND} --build ${WORK}/build -j 2)

# a small object set (not the 1600-object built-in one), then the study
set(env ${CMAKE_COMMAND} -E env MECHSEARCH_CACHE=${WORK}/cache)
run_step(objects ${env} ${prefix}/bin/mechsearch objects generate --count 26 --jobs 2
         --out ${WORK}/objects)
run_step(run ${env} ${WORK}/build/custom_policy ${WORK}/study ${WORK}/objects)

# the installed Python package, when it was built: imported from the prefix, one episode
if(DEFINED ENV{MECHSEARCH_TEST_PYTHON} AND EXISTS ${prefix}/$ENV{MECHSEARCH_TEST_PYTHON_DIR}/mechsearch)
  file(WRITE ${WORK}/installed_package.py [=[
import sys
import mechsearch
prefix, objects = sys.argv[1], sys.argv[2]
assert mechsearch.__file__.startswith(prefix), mechsearch.__file__
env = mechsearch.SearchEnv(num_objects=4, objects=objects, rgb=False)
obs, info = env.reset(seed=0)
obs, reward, terminated, truncated, info = env.step(env.policy_action("largest-first"))
assert info["action"] is not None and info["action"]["primitive"] in ("suction", "jaw")
print("installed package:", mechsearch.__file__, info["action"]["primitive"], info["action"]["success"])
]=])
  run_step(python ${env} PYTHONPATH=${prefix}/$ENV{MECHSEARCH_TEST_PYTHON_DIR}
           $ENV{MECHSEARCH_TEST_PYTHON} ${WORK}/installed_package.py ${prefix} ${WORK}/objects)
endif()
