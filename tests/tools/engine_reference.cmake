# Determinism across machines (ctest engine_reference): reruns the committed reference trials
# (tests/data/engine_reference/MODE: the seed's five policies on heaps 0-9 of 10, made with
# one worker) with two workers on this machine and requires every trial to come out the same
# action for action (`study compare`: actions and outcomes, timings aside). Nothing outside
# WORK is written (the object cache included).
#   cmake -DCLI=<mechsearch> -DREF=<reference folder> -DWORK=<scratch folder> -P engine_reference.cmake
foreach(required CLI REF WORK)
  if(NOT ${required})
    message(FATAL_ERROR "engine_reference.cmake: -D${required}=... is required")
  endif()
endforeach()

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(env ${CMAKE_COMMAND} -E env MECHSEARCH_CACHE=${WORK}/cache)

foreach(mode seed physical)
  # the reference's study, as its run.json records it
  file(READ ${REF}/${mode}/run.json manifest)
  string(JSON heaps GET "${manifest}" heaps)
  string(JSON size GET "${manifest}" sizes 0)
  string(JSON seed GET "${manifest}" seed)
  execute_process(COMMAND ${env} ${CLI} study run --simulator ${mode} --num-objects ${size}
                          --heaps ${heaps} --seed ${seed} --policies seed --jobs 2
                          --out ${WORK}/${mode}
                  RESULT_VARIABLE rc OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${mode}: study run failed (${rc})")
  endif()
  execute_process(COMMAND ${CLI} study compare ${REF}/${mode} ${WORK}/${mode}
                          --json ${WORK}/${mode}.json
                  RESULT_VARIABLE rc OUTPUT_VARIABLE shown)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${mode}: study compare failed (${rc})")
  endif()
  # every reference trial rerun, every one identical
  file(READ ${WORK}/${mode}.json compared)
  string(JSON shared GET "${compared}" shared_trials)
  string(JSON identical GET "${compared}" identical_trials)
  file(READ ${REF}/${mode}/trials.jsonl trials)
  string(REGEX MATCHALL "\n" ends "${trials}")
  list(LENGTH ends expected)
  message(STATUS "${mode}: ${identical} of ${shared} trials identical (reference: ${expected})")
  if(NOT shared EQUAL expected OR NOT identical EQUAL expected)
    message(FATAL_ERROR "${mode}: ${identical} of ${expected} reference trials identical "
                        "action for action (${shared} rerun):\n${shown}")
  endif()
endforeach()
