# ctest helper (cmake -P): the `ase` program writing its results to a pipe whose reader
# has already exited (`ase run MODEL | head -c 0`): exit code 5 with a message naming
# standard output, never death by SIGPIPE (141) or exit 0.
#   cmake -DASE=<ase> -DMODEL=model.json -P check_pipe.cmake
# The reader is `cmake -E true`, which exits without reading; the program reads and fits
# the model first, so the reader is gone before the first write.
execute_process(COMMAND ${ASE} fit ${MODEL} --quiet COMMAND ${CMAKE_COMMAND} -E true
                RESULTS_VARIABLE rcs ERROR_VARIABLE err)
message(STATUS "exit codes ${rcs}; standard error:\n${err}")
list(GET rcs 0 rc)
if(NOT rc STREQUAL "5")
  message(FATAL_ERROR "ase exited with '${rc}' writing to a closed pipe, expected 5")
endif()
if(NOT err MATCHES "writing the results to standard output failed: Broken pipe")
  message(FATAL_ERROR "standard error does not name the broken pipe")
endif()
