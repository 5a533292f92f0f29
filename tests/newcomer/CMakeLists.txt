# newcomer/docs: tests/newcomer/newcomer.py follows the README and docs/tutorial.md from
# a fresh clone (git clone of the source tree: the committed state) with this build's
# ase program, compiled library and Python module instead of building the two workflows
# again. Label "newcomer"; about a minute (two C++ snippets compiled against
# the compiled library). Not under sanitizers: the snippets link the library without them.
set(ase_newcomer_reason "")
if(ASE_SANITIZE)
  set(ase_newcomer_reason "ASE_SANITIZE is set")
elseif(NOT TARGET ase_cli OR NOT TARGET ase_compiled)
  set(ase_newcomer_reason "it needs the ase program and the compiled library (ASE_BUILD_EXAMPLES, ASE_BUILD_COMPILED)")
endif()
set(ase_newcomer_python ${Python3_EXECUTABLE})
if(NOT ase_newcomer_python)
  find_program(ase_newcomer_python NAMES python3)
endif()
if(NOT ase_newcomer_reason AND NOT ase_newcomer_python)
  set(ase_newcomer_reason "no python3 to run tests/newcomer/newcomer.py")
endif()
if(ase_newcomer_reason)
  add_test(NAME "newcomer/docs skipped: ${ase_newcomer_reason}" COMMAND ${CMAKE_COMMAND} -E true)
  set_tests_properties("newcomer/docs skipped: ${ase_newcomer_reason}" PROPERTIES DISABLED TRUE LABELS newcomer)
  return()
endif()
set(ase_newcomer_args "")
if(TARGET ase_io_compiled)  # ase::io's JSON readers and writers (the snippets that read a model file)
  list(APPEND ase_newcomer_args --compiled-io $<TARGET_FILE:ase_io_compiled>)
endif()
if(TARGET ase_python)
  list(APPEND ase_newcomer_args --python ${Python3_EXECUTABLE})
endif()
# what a user's build adds when ase links LAPACK (the default when one is found): the
# definitions of ase::ase (the compiled library), and the LAPACK libraries
if(ASE_USE_LAPACK)
  string(REPLACE ";" "," ase_newcomer_libs "${LAPACK_LIBRARIES}")  # one argument, comma-separated
  list(APPEND ase_newcomer_args "--defines=ASE_USE_LAPACK=1,ASE_COMPILED_WITH_LAPACK=1" "--libs=${ase_newcomer_libs}")
endif()
add_test(NAME newcomer/docs
  COMMAND ${ase_newcomer_python} ${CMAKE_CURRENT_SOURCE_DIR}/newcomer.py
          --source ${PROJECT_SOURCE_DIR} --build ${CMAKE_BINARY_DIR} --cxx ${CMAKE_CXX_COMPILER}
          --compiled $<TARGET_FILE:ase_compiled>
          "--include-dirs=$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>;$<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>"
          --work ${CMAKE_CURRENT_BINARY_DIR}/work ${ase_newcomer_args})
set_tests_properties(newcomer/docs PROPERTIES LABELS newcomer TIMEOUT 900)
