# The Python module `ase` (pybind11): built when ASE_BUILD_PYTHON is ON, or AUTO (the
# default) and an interpreter with numpy, its development files and pybind11 are found.
# Tests: pytest on python/tests (ctest label "python"), skipped with a message otherwise.
#
# The interpreter: Python3_EXECUTABLE when given; otherwise the first of `python3` on the
# PATH and /usr/bin/python3 that imports numpy and pybind11 (a PATH may put another
# python3 without numpy first, e.g. pyenv's; Debian's python3-numpy and python3-pybind11
# belong to /usr/bin/python3).
set(ase_python_reason "")
if(ASE_SANITIZE)
  # an extension compiled with sanitizers cannot load into an uninstrumented interpreter
  set(ase_python_reason "ASE_SANITIZE is set (${ASE_SANITIZE})")
elseif(NOT TARGET ase::io)
  set(ase_python_reason "ase::io (nlohmann/json) is not built (ASE_BUILD_IO=OFF)")
endif()

set(ase_pybind11_dir "")
if(NOT ase_python_reason AND NOT Python3_EXECUTABLE)
  set(ase_python_candidates "")
  find_program(ase_python_on_path NAMES python3 NO_CACHE)
  if(ase_python_on_path)
    list(APPEND ase_python_candidates ${ase_python_on_path})
  endif()
  list(APPEND ase_python_candidates /usr/bin/python3 /usr/local/bin/python3)
  foreach(py IN LISTS ase_python_candidates)
    if(EXISTS ${py})
      execute_process(COMMAND ${py} -c "import numpy, pybind11; print(pybind11.get_cmake_dir())"
                      RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
      if(rc EQUAL 0)
        set(Python3_EXECUTABLE ${py} CACHE FILEPATH "Python interpreter of the ase module (has numpy and pybind11)")
        set(ase_pybind11_dir ${out})
        break()
      endif()
    endif()
  endforeach()
  if(NOT Python3_EXECUTABLE)
    set(ase_python_reason "no python3 that imports numpy and pybind11 (tried: ${ase_python_candidates}; "
                          "Debian: python3-dev python3-numpy python3-pybind11 pybind11-dev)")
  endif()
endif()

if(NOT ase_python_reason)
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
  if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT Python3_Development.Module_FOUND)
    set(ase_python_reason "Python3 ${Python3_EXECUTABLE}: Development.Module or NumPy not found (python3-dev, python3-numpy)")
  endif()
endif()
if(NOT ase_python_reason)
  if(NOT ase_pybind11_dir)
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pybind11; print(pybind11.get_cmake_dir())"
                    OUTPUT_VARIABLE ase_pybind11_dir ERROR_QUIET OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif()
  find_package(pybind11 2.6 CONFIG QUIET HINTS ${ase_pybind11_dir})
  if(NOT pybind11_FOUND)
    set(ase_python_reason "pybind11 not found (pybind11-dev / python3-pybind11)")
  endif()
endif()

if(ase_python_reason)
  if(ASE_BUILD_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "ase: ASE_BUILD_PYTHON=ON but the Python module cannot be built: ${ase_python_reason}")
  endif()
  message(STATUS "ase: Python module not built: ${ase_python_reason}")
  if(ASE_BUILD_TESTS)
    # shows in ctest's output as "Not Run (Disabled)", with the reason in the test's name
    add_test(NAME "python/skipped: ${ase_python_reason}" COMMAND ${CMAKE_COMMAND} -E true)
    set_tests_properties("python/skipped: ${ase_python_reason}" PROPERTIES DISABLED TRUE LABELS python)
  endif()
  return()
endif()

message(STATUS "ase: Python module with ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, numpy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")
set(ase_python_dir ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(ase_python MODULE src/module.cpp)
set_target_properties(ase_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${ase_python_dir}/ase)
# ase::ase: with the compiled library built (position independent code) the module's
# translation unit compiles the bindings only
target_link_libraries(ase_python PRIVATE ase::io ase::ase)
# the pure-Python part of the package, next to the extension
add_custom_command(TARGET ase_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/ase/__init__.py ${ase_python_dir}/ase/__init__.py)

if(ASE_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE ase_no_pytest ERROR_QUIET OUTPUT_QUIET)
  if(ase_no_pytest)
    message(STATUS "ase: pytest not found for ${Python3_EXECUTABLE}: the Python tests are skipped (python3-pytest)")
    add_test(NAME "python/skipped: pytest not found for ${Python3_EXECUTABLE}" COMMAND ${CMAKE_COMMAND} -E true)
    set_tests_properties("python/skipped: pytest not found for ${Python3_EXECUTABLE}" PROPERTIES DISABLED TRUE LABELS python)
  else()
    add_test(NAME python/pytest
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python/pytest PROPERTIES LABELS "python" TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${ase_python_dir};ASE_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endif()
endif()
