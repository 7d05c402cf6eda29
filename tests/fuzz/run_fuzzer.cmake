# Runs one libFuzzer target for a bounded time (CTest test fuzz.<target>, tests/fuzz/CMakeLists.txt).
#   cmake -DFUZZER=<exe> -DWORK=<dir> -DARTIFACTS=<dir> -DSEEDS=<dir;dir> [-DDICT=<file>]
#         -DSECONDS=<n> -DRSS_LIMIT_MB=<n> -DTIMEOUT_S=<n> -P run_fuzzer.cmake
# libFuzzer writes new inputs only into the first corpus folder, so that is WORK (emptied first:
# every run starts from the committed seeds alone and is comparable); the seed folders come
# after it and are only read. Seed folders that do not exist (no regressions yet) are left out.

foreach(v FUZZER WORK ARTIFACTS SEEDS SECONDS RSS_LIMIT_MB TIMEOUT_S)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_fuzzer.cmake: -D${v}=... is required")
  endif()
endforeach()

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK} ${ARTIFACTS})
set(corpora ${WORK})
foreach(d IN LISTS SEEDS)
  if(IS_DIRECTORY ${d})
    list(APPEND corpora ${d})
  endif()
endforeach()
set(dict_arg "")
if(DEFINED DICT)
  set(dict_arg -dict=${DICT})
endif()

execute_process(
  COMMAND ${FUZZER}
    -max_total_time=${SECONDS}
    -rss_limit_mb=${RSS_LIMIT_MB}
    -timeout=${TIMEOUT_S}
    -print_final_stats=1
    -artifact_prefix=${ARTIFACTS}/
    ${dict_arg}
    ${corpora}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${FUZZER} failed (${rc}); the input is in ${ARTIFACTS}/. Save it under "
                      "tests/fuzz/regressions/<target>/ once fixed (docs/RELIABILITY.md, Fuzzing).")
endif()
