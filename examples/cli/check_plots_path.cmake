# ctest helper (cmake -P): `--plots DIR` with a hostile DIR (quotes, `;`, `$(...)`)
# must create a directory of exactly that name and run no command. The old
# `mkdir -p '<DIR>'` through a shell would have run both `touch` commands below.
#   cmake -DASE=<ase> -DMODEL=<model.json> -DBASE=<scratch dir> -P check_plots_path.cmake
file(REMOVE_RECURSE ${BASE})
file(MAKE_DIRECTORY ${BASE})
set(dir "x\"y'; touch pwned1; echo \"$(touch pwned2)\" `touch pwned3` '")
execute_process(COMMAND ${ASE} fit ${MODEL} -o out.json --plots "${dir}" --quiet
                WORKING_DIRECTORY ${BASE} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ase exited with ${rc}: ${err}")
endif()
foreach(f pwned1 pwned2 pwned3)
  if(EXISTS ${BASE}/${f})
    message(FATAL_ERROR "${BASE}/${f} exists: a shell ran part of the --plots argument")
  endif()
endforeach()
if(NOT EXISTS "${BASE}/${dir}/rfa-fit.svg")
  file(GLOB got RELATIVE ${BASE} ${BASE}/*)
  message(FATAL_ERROR "the plot directory was not created under its literal name; found: ${got}")
endif()
message(STATUS "plot written to the literal directory '${dir}', no command ran")
