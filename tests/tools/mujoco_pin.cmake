# Configure refuses a MuJoCo other than the pinned one (ctest mujoco_pin): release folders
# whose headers say 2.2.2, 3.3.0 (both in the older version code) and 4.1.0, each refused naming
# the version found and the pin; the pinned one found through -DMUJOCO_ROOT configures.
#   cmake -DSRC=<source tree> -DWORK=<scratch folder> -DPINNED_ROOT=<folder of the pinned one> -P mujoco_pin.cmake
file(REMOVE_RECURSE ${WORK})
foreach(case "222;2.2.2" "330;3.3.0" "4001000;4.1.0")
  list(GET case 0 code)
  list(GET case 1 shown)
  set(root ${WORK}/mujoco-${shown})
  file(WRITE ${root}/include/mujoco/mujoco.h "#define mjVERSION_HEADER ${code}\n")
  file(WRITE ${root}/lib/libmujoco.so "")
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC}/tests/tools/mujoco_pin -B ${WORK}/build-${shown}
                          -DMUJOCO_ROOT=${root}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "MuJoCo ${shown} was accepted:\n${out}")
  endif()
  string(REPLACE "\n" " " err "${err}")
  if(NOT err MATCHES "MuJoCo ${shown} found" OR NOT err MATCHES "pinned")
    message(FATAL_ERROR "MuJoCo ${shown} refused without naming it and the pin:\n${err}")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC}/tests/tools/mujoco_pin -B ${WORK}/build-pinned
                        -DMUJOCO_ROOT=${PINNED_ROOT}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the pinned MuJoCo in ${PINNED_ROOT} was refused:\n${err}")
endif()
