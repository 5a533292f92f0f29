# Runs the header-only and the compiled-mode probe and requires bit-identical output.
execute_process(COMMAND ${HEADER_ONLY} OUTPUT_VARIABLE a RESULT_VARIABLE ra)
execute_process(COMMAND ${COMPILED} OUTPUT_VARIABLE b RESULT_VARIABLE rb)
if(NOT ra EQUAL 0 OR NOT rb EQUAL 0)
  message(FATAL_ERROR "probe failed: header-only exit ${ra}, compiled exit ${rb}")
endif()
if(NOT a STREQUAL b)
  file(WRITE ${WORK}/probe-header-only.txt "${a}")
  file(WRITE ${WORK}/probe-compiled.txt "${b}")
  message(FATAL_ERROR "header-only and compiled-mode results differ: compare ${WORK}/probe-header-only.txt "
                      "and ${WORK}/probe-compiled.txt")
endif()
string(LENGTH "${a}" n)
message(STATUS "header-only and compiled mode agree bit for bit (${n} bytes of hexadecimal floats)")
