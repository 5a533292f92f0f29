# ctest helper (cmake -P): runs `ase run MODEL` with --threads 1 and --threads 2 and
# requires the two results files to be identical byte for byte (the flutter sweeps
# compute every velocity by the same code whatever the thread count).
#   cmake -DASE=<ase> -DMODEL=model.json -DOUT=<prefix> -P check_threads.cmake
foreach(n 1 2)
  execute_process(COMMAND ${ASE} run ${MODEL} -o ${OUT}-threads${n}.json --threads ${n} --quiet
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc MATCHES "^[0-9]+$" OR rc GREATER 6 OR rc EQUAL 1 OR rc EQUAL 2 OR rc EQUAL 3 OR rc EQUAL 5)
    message(FATAL_ERROR "ase --threads ${n} exited with '${rc}': ${err}")
  endif()
  set(rc${n} ${rc})
endforeach()
if(NOT rc1 STREQUAL rc2)
  message(FATAL_ERROR "exit codes differ: ${rc1} (1 thread) vs ${rc2} (2 threads)")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT}-threads1.json ${OUT}-threads2.json
                RESULT_VARIABLE same)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "the results with --threads 1 and --threads 2 differ (${OUT}-threads1.json, ${OUT}-threads2.json)")
endif()
message(STATUS "identical results with 1 and 2 threads (exit code ${rc1})")
