# ctest helper (cmake -P): the `ase` program writing its results to a pipe whose reader
# has gone (`ase fit MODEL | head -c 0`): exit code 5 with a message naming standard
# output, never death by SIGPIPE (141) or exit 0.
#   cmake -DASE=<ase> -DPIPE=<closed_pipe> -DMODEL=model.json -P check_pipe.cmake
execute_process(COMMAND ${PIPE} ${ASE} fit ${MODEL} --quiet RESULT_VARIABLE rc ERROR_VARIABLE err)
message(STATUS "exit code ${rc}; standard error:\n${err}")
if(NOT rc STREQUAL "5")
  message(FATAL_ERROR "ase exited with '${rc}' writing to a closed pipe, expected 5")
endif()
if(NOT err MATCHES "ase: writing the results to standard output failed: Broken pipe")
  message(FATAL_ERROR "standard error does not name the broken pipe")
endif()
