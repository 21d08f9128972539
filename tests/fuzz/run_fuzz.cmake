# A bounded libFuzzer smoke run over a committed seed corpus, for ctest.
#   cmake -DFUZZER=path -DCORPUS=dir -DWORK=dir [-DDICT=file] [-DRUNS=20000]
#         [-DMAX_TIME=20] [-DMAX_LEN=4096] [-DSEED=1] -P run_fuzz.cmake
# New inputs go to WORK/corpus (never into the committed corpus); a crash, leak or
# timeout leaves its reproducer in WORK/artifacts and fails the test.
foreach(var FUZZER CORPUS WORK)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_fuzz.cmake: ${var} is not set")
  endif()
endforeach()
if(NOT EXISTS "${FUZZER}")
  message(FATAL_ERROR "fuzzer not built: ${FUZZER}")
endif()
if(NOT DEFINED RUNS)
  set(RUNS 20000)
endif()
if(NOT DEFINED MAX_TIME)
  set(MAX_TIME 20)
endif()
if(NOT DEFINED MAX_LEN)
  set(MAX_LEN 4096)
endif()
if(NOT DEFINED SEED)
  set(SEED 1)
endif()

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/corpus" "${WORK}/artifacts")
set(args
  -runs=${RUNS} -max_total_time=${MAX_TIME} -max_len=${MAX_LEN} -seed=${SEED}
  -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
  -artifact_prefix=${WORK}/artifacts/)
if(DEFINED DICT AND EXISTS "${DICT}")
  list(APPEND args -dict=${DICT})
endif()

# The fuzzer stops by itself; the outer bound only guards against a hang outside it.
math(EXPR hard_limit "${MAX_TIME} + 60")
execute_process(
  COMMAND "${FUZZER}" ${args} "${WORK}/corpus" "${CORPUS}"
  WORKING_DIRECTORY "${WORK}"
  RESULT_VARIABLE rc
  TIMEOUT ${hard_limit})
file(GLOB artifacts "${WORK}/artifacts/*")
if(NOT rc EQUAL 0 OR artifacts)
  message(FATAL_ERROR "fuzz run failed (exit ${rc}); reproducers: ${artifacts}\n"
                      "replay one with: ${FUZZER} <reproducer>")
endif()
