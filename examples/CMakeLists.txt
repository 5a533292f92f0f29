# Examples. ase_demo is the README's first command (cmake --workflow --preset demo).
# The examples link ase::ase as a user does: with the compiled library built (the default)
# their translation units compile none of the double pipeline.
# ASE_EXAMPLES_CLANG_OPTIMIZATION: the optimization flag of the example programs and of the
# ase program when the compiler is clang and ase::ase is the compiled library (empty: the build
# type's). The check preset sets -O0, as for the test modules: their numerical work runs in
# the library's objects (the build type's -O1), which then come first on the link line so
# that the linker keeps the library's copy of an inline function both emit (see
# tests/CMakeLists.txt). That compiles them in less than half the time under the sanitizers
# and leaves the cli tests' run time as it was (docs/performance.md).
set(ASE_EXAMPLES_CLANG_OPTIMIZATION "" CACHE STRING
    "Optimization flag for the examples and the ase program with clang and the compiled library (e.g. -O0; empty: the build type's)")
function(ase_add_example name)
  if(TARGET ase_compiled AND ASE_EXAMPLES_CLANG_OPTIMIZATION AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    add_executable(${name} $<TARGET_OBJECTS:ase_compiled> ${ARGN})
    target_compile_options(${name} PRIVATE ${ASE_EXAMPLES_CLANG_OPTIMIZATION})
  else()
    add_executable(${name} ${ARGN})
  endif()
endfunction()

ase_add_example(ase_demo demo.cpp)
target_link_libraries(ase_demo PRIVATE ase::ase)
add_custom_target(run_demo COMMAND ase_demo WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                  USES_TERMINAL COMMENT "Running the ase demo")
add_dependencies(run_demo ase_demo)

# Further examples: every examples/example_*.cpp is a small program of its own.
file(GLOB ase_examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/example_*.cpp)
foreach(src IN LISTS ase_examples)
  get_filename_component(name ${src} NAME_WE)
  ase_add_example(${name} ${src})
  target_link_libraries(${name} PRIVATE ase::ase)
endforeach()

# The README's "analysis in one call": a model file analyzed through ase::analysis
# (needs the optional I/O target for the model reader).
if(TARGET ase::io)
  ase_add_example(ase_analyze_model analyze_model.cpp)
  target_link_libraries(ase_analyze_model PRIVATE ase::io ase::ase)
  target_compile_definitions(ase_analyze_model PRIVATE
    ASE_EXAMPLE_MODEL="${CMAKE_CURRENT_SOURCE_DIR}/models/typical-section-3dof-control.json")
endif()

# The data set the repository ships (examples/data: its generator and a regeneration test).
add_subdirectory(data)

# The ase command-line program needs the optional I/O target.
if(TARGET ase::io AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()

# The parameter-study example (docs/scale-out.md): ase_study needs only nlohmann/json; its
# end-to-end test runs the ase program.
if(TARGET ase::io)
  add_subdirectory(study)
endif()

# The examples run as tests too (under ASan + UBSan in CI), not only compiled: the demo
# exits non-zero when a result disagrees with its reference, analyze_model when the
# analysis reports a finding.
if(ASE_BUILD_TESTS)
  add_test(NAME examples/demo COMMAND ase_demo WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(examples/demo PROPERTIES LABELS "unit;examples")
  foreach(src IN LISTS ase_examples)
    get_filename_component(name ${src} NAME_WE)
    add_test(NAME examples/${name} COMMAND ${name})
    set_tests_properties(examples/${name} PROPERTIES LABELS "unit;examples")
  endforeach()
  if(TARGET ase_analyze_model)
    add_test(NAME examples/analyze_model COMMAND ase_analyze_model)
    set_tests_properties(examples/analyze_model PROPERTIES LABELS "unit;examples")
  endif()
endif()
