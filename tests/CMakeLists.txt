# ase test suite: one executable per module, one ctest test per Catch2 test case.
#
# Test files are found by glob: tests/<module>/test_<header>.cpp mirrors
# include/ase/<module>/<header>.hpp; the files of a module form the executable
# test_<module>, and its ctest tests are named "<module>/<test case>".

# ---- Catch2: v3 if found, else v2 (Debian's catch2 2.13.10), else fetch v3 --
find_package(Catch2 3 QUIET CONFIG)
if(Catch2_FOUND)
  set(ASE_CATCH2_MAJOR 3)
else()
  find_package(Catch2 2 QUIET CONFIG)
  if(Catch2_FOUND)
    set(ASE_CATCH2_MAJOR 2)
  else()
    message(STATUS "ase: Catch2 not found, fetching v3.4.0")
    FetchContent_Declare(Catch2
      URL https://github.com/catchorg/Catch2/archive/refs/tags/v3.4.0.tar.gz
      URL_HASH SHA256=122928b814b75717316c71af69bd2b43387643ba076a6ec16e7882bfb2dfacbb)
    FetchContent_MakeAvailable(Catch2)
    list(APPEND CMAKE_MODULE_PATH ${catch2_SOURCE_DIR}/extras)
    set(ASE_CATCH2_MAJOR 3)
  endif()
endif()
message(STATUS "ase: testing with Catch2 v${ASE_CATCH2_MAJOR}")
if(Catch2_DIR)
  list(APPEND CMAKE_MODULE_PATH ${Catch2_DIR})
endif()
include(Catch)

# Warnings for our own code only (target-level, never global).
add_library(ase_test_options INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(ase_test_options INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
endif()
target_compile_definitions(ase_test_options INTERFACE
  ASE_CATCH2_MAJOR=${ASE_CATCH2_MAJOR}
  ASE_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  ASE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  # Eigen's allocation guard (Eigen::internal::set_is_malloc_allowed), used by
  # tests that prove fixed-size code never allocates; it must be defined before
  # the first Eigen include of a unity translation unit, so it is on for all.
  EIGEN_RUNTIME_NO_MALLOC)
target_include_directories(ase_test_options INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# The optimization level of the test modules (not of the compiled library, the examples and the
# ase program, whose run time the cli tests depend on) when the compiler is clang; empty:
# the build type's. The check preset sets -O0: clang spends about as long optimizing at -O1
# as instantiating, so a module compiles in less than half the CPU at -O0, while its
# numerical work runs in the -O1 compiled library. g++ costs about the same at either
# level, so it keeps the preset's -O1 (docs/performance.md has the measurements).
set(ASE_TEST_CLANG_OPTIMIZATION "" CACHE STRING
    "Optimization flag for the test modules when the compiler is clang (e.g. -O0; empty: the build type's)")
if(ASE_TEST_CLANG_OPTIMIZATION AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(ase_test_options INTERFACE ${ASE_TEST_CLANG_OPTIMIZATION})
endif()

# The suite links ase::ase as a user does: the compiled library when it is built (the
# check and asan-ubsan presets), the headers alone with -DASE_BUILD_COMPILED=OFF. Header-only
# mode is also checked by compiled/bit-for-bit, the consumer builds, the demo and the benchmarks.
if(TARGET ase_compiled)
  # The suite defines EIGEN_RUNTIME_NO_MALLOC (above); Eigen's allocation functions are
  # inline and differ with it, so the library the suite links must be compiled with it
  # too, or the two definitions break the one-definition rule and a no-heap check may
  # run the unchecked one. It changes nothing unless a test forbids allocation. Public in
  # this build tree, so the examples, the ase program and the Python module, which link the
  # same library, are compiled with it too; not part of the installed interface.
  target_compile_definitions(ase_compiled PUBLIC $<BUILD_INTERFACE:EIGEN_RUNTIME_NO_MALLOC>)
endif()
add_library(ase_test_main STATIC support/main.cpp)
# the support libraries, like the modules below, need only the compile flags of what they
# link, not its build: they do not wait for the compiled library
set_target_properties(ase_test_main PROPERTIES OPTIMIZE_DEPENDENCIES ON)
target_link_libraries(ase_test_main PUBLIC ase::ase ase_test_options)
if(ASE_CATCH2_MAJOR EQUAL 3)
  target_link_libraries(ase_test_main PUBLIC Catch2::Catch2WithMain)
else()
  target_link_libraries(ase_test_main PUBLIC Catch2::Catch2)
endif()

# The minimum-state fit as a fixture (support/rfa_fit.hpp), compiled once for the
# modules that include it rather than once per module; tests/rfa tests
# the fit itself. Not part of ase_test_main, so modules that do not need it do not
# wait for it.
add_library(ase_test_rfa_fit STATIC support/rfa_fit.cpp)
set_target_properties(ase_test_rfa_fit PROPERTIES OPTIMIZE_DEPENDENCIES ON)
target_link_libraries(ase_test_rfa_fit PUBLIC ase::ase ase_test_options)

# The strip-wing model and the exact k-method reference, for the modules that use them as
# input (support/models_fixture.hpp); tests/models and tests/flutter test them.
add_library(ase_test_models STATIC support/models_fixture.cpp)
set_target_properties(ase_test_models PROPERTIES OPTIMIZE_DEPENDENCIES ON)
target_link_libraries(ase_test_models PUBLIC ase::ase ase_test_options)

# One executable per module, test_<module>, from every tests/<module>/test_*.cpp.
# The files of a module are compiled as one translation unit (CMake unity build):
# they instantiate the same solvers, and with g++ the instantiation, not the
# parsing, is what costs (docs/architecture.md, "Why the layout is what it is").
# ASE_TEST_UNITY=OFF compiles the files
# separately for quick edit-compile cycles on one file. File-local helpers live
# in a namespace named after the file so the files can share a translation unit.
option(ASE_TEST_UNITY "Compile each test module as one translation unit" ON)
file(GLOB_RECURSE ase_test_sources CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
list(FILTER ase_test_sources EXCLUDE REGEX "/consumer/")
set(ase_test_modules "")
foreach(src IN LISTS ase_test_sources)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(module ${dir} NAME)
  list(APPEND ase_test_modules ${module})
  list(APPEND ase_test_sources_${module} ${src})
endforeach()
list(REMOVE_DUPLICATES ase_test_modules)
# Longest compiles first: the Makefile generator starts targets in the order they
# are defined, and with -j2 a long module started last leaves one core idle at the
# end. Order by g++ -O1 CPU of the module's unity TU; modules not listed follow in glob
# order.
set(ase_test_modules_by_cost margins statespace flutter modal rfa gust analysis models io linalg)
set(ordered "")
foreach(module IN LISTS ase_test_modules_by_cost)
  if(module IN_LIST ase_test_modules)
    list(APPEND ordered ${module})
  endif()
endforeach()
list(REMOVE_ITEM ase_test_modules ${ordered})
set(ase_test_modules ${ordered} ${ase_test_modules})
foreach(module IN LISTS ase_test_modules)
  set(target test_${module})
  # The module's sources are compiled in an OBJECT library that does not wait for the
  # libraries it links (OPTIMIZE_DEPENDENCIES): with the Makefile generator, the default of
  # the README's command, a target's sources are otherwise compiled only after every target
  # it links is built, so no test module would start before the compiled library (one long
  # translation unit) was done, and one core would idle. Ninja already overlaps them.
  # Only the executable, which links, waits.
  add_library(${target}_objects OBJECT ${ase_test_sources_${module}})
  set_target_properties(${target}_objects PROPERTIES OPTIMIZE_DEPENDENCIES ON)
  set(libs ase_test_main)
  foreach(fixture rfa_fit models_fixture)
    foreach(src IN LISTS ase_test_sources_${module})
      file(STRINGS ${src} uses_fixture REGEX "#include \"support/${fixture}.hpp\"")
      if(uses_fixture)
        if(fixture STREQUAL "rfa_fit")
          list(APPEND libs ase_test_rfa_fit)
        else()
          list(APPEND libs ase_test_models)
        endif()
        break()
      endif()
    endforeach()
  endforeach()
  if(TARGET ase::io AND (module STREQUAL "io" OR module STREQUAL "analysis"))  # analysis: the BAH wing from OP4
    list(APPEND libs ase::io)
  endif()
  # design: the optimizer tests use the NLopt back end (optional: without NLopt they are not built)
  if(module STREQUAL "design")
    find_package(NLopt QUIET CONFIG)
    if(TARGET NLopt::nlopt)
      list(APPEND libs NLopt::nlopt)
      target_compile_definitions(${target}_objects PRIVATE ASE_TEST_NLOPT=1)
    endif()
  endif()
  target_link_libraries(${target}_objects PRIVATE ${libs})
  if(TARGET ase_compiled)
    # The library's objects come first on the link line. An inline function or an
    # implicit template instantiation that both the library and a test module emit is one
    # COMDAT group, and the linker keeps the first copy it reads: with the archive after
    # the module's objects, that was the module's copy, so with the check preset's -O0
    # modules the -O1 library ran -O0 helpers (HessenbergLU, RealQZ, ...), many times
    # slower. Same source, same flags otherwise, so which copy is kept changes no result
    # (ODR), only speed.
    set(lib_objects $<TARGET_OBJECTS:ase_compiled>)
    if(TARGET ase_io_compiled AND ase::io IN_LIST libs)
      list(APPEND lib_objects $<TARGET_OBJECTS:ase_io_compiled>)
    endif()
    add_executable(${target} ${lib_objects} $<TARGET_OBJECTS:${target}_objects>)
  else()
    add_executable(${target} $<TARGET_OBJECTS:${target}_objects>)
  endif()
  target_link_libraries(${target} PRIVATE ${libs})
  if(ASE_TEST_UNITY)
    set_target_properties(${target}_objects PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH
                                                       UNITY_BUILD_BATCH_SIZE 0)
  endif()
  catch_discover_tests(${target} TEST_PREFIX "${module}/"
                       PROPERTIES LABELS "unit;${module}")
endforeach()

# The peak heap of reading a model (io/parse_memory.cpp, docs/model-format.md "Limits"): its
# own executable, since it replaces malloc to count the heap. Under a sanitizer that replaces
# malloc itself (ASan, TSan, MSan) it exits 77 and ctest reports it skipped.
if(TARGET ase::io)
  if(TARGET ase_compiled)  # the library's objects first, as for the modules above
    add_executable(test_io_parse_memory $<TARGET_OBJECTS:ase_compiled> $<TARGET_OBJECTS:ase_io_compiled>
                                        io/parse_memory.cpp)
  else()
    add_executable(test_io_parse_memory io/parse_memory.cpp)
  endif()
  target_link_libraries(test_io_parse_memory PRIVATE ase::io ase::ase ase_test_options)
  add_test(NAME io/parse_memory COMMAND test_io_parse_memory WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(io/parse_memory PROPERTIES SKIP_RETURN_CODE 77 LABELS "unit;io")
endif()

# The Lyapunov solver's two builds. With ASE_USE_LAPACK (the default whenever CMake finds a
# LAPACK) the suite above runs the LAPACK backend, and the backend's test file is built a
# second time as a header-only user without LAPACK builds it: no ase::ase (so neither
# ASE_USE_LAPACK nor the compiled library) and no LAPACK on the link line. Without ASE_USE_LAPACK
# the file is built a second time with the backend compiled in, when a LAPACK is found.
if(ASE_USE_LAPACK)
  add_executable(test_linalg_eigen_only linalg/test_lapack.cpp linalg/test_eigen_solver.cpp linalg/test_complex_lu.cpp
                 support/main.cpp)
  target_include_directories(test_linalg_eigen_only PRIVATE ${PROJECT_SOURCE_DIR}/include)
  target_compile_features(test_linalg_eigen_only PRIVATE cxx_std_17)
  target_link_libraries(test_linalg_eigen_only PRIVATE Eigen3::Eigen ase_test_options)
  if(ASE_CATCH2_MAJOR EQUAL 3)
    target_link_libraries(test_linalg_eigen_only PRIVATE Catch2::Catch2WithMain)
  else()
    target_link_libraries(test_linalg_eigen_only PRIVATE Catch2::Catch2)
  endif()
  catch_discover_tests(test_linalg_eigen_only TEST_PREFIX "linalg/eigen-only/"
                       PROPERTIES LABELS "unit;linalg")
else()
  find_package(LAPACK QUIET)
  if(LAPACK_FOUND)
    add_executable(test_linalg_lapack linalg/test_lapack.cpp linalg/test_eigen_solver.cpp linalg/test_complex_lu.cpp)
    target_link_libraries(test_linalg_lapack PRIVATE ase_test_main LAPACK::LAPACK)
    target_compile_definitions(test_linalg_lapack PRIVATE ASE_USE_LAPACK=1)
    catch_discover_tests(test_linalg_lapack TEST_PREFIX "linalg/lapack-backend/"
                         PROPERTIES LABELS "unit;linalg")
  else()
    message(STATUS "ase: LAPACK not found, the LAPACK backend's tests are not built")
  endif()
endif()

# ---- header self-containment: every public header compiles on its own, as C++20
# One ctest test per header (so a failure names it, and ctest -j runs them in
# parallel). Include hygiene does not depend on the compiler, and clang parses
# these headers about three times faster than g++, so clang is used when present;
# the language mode is C++20, which also checks the library against the next
# standard (the test suite itself compiles everything as C++17).
file(GLOB_RECURSE ase_public_headers CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/ase/*.hpp)
find_program(ASE_HEADER_CHECK_CXX NAMES clang++ clang++-16 clang++-15 clang++-14
             DOC "compiler for the header self-containment check (default: the project's)")
if(NOT ASE_HEADER_CHECK_CXX)
  set(ASE_HEADER_CHECK_CXX ${CMAKE_CXX_COMPILER})
endif()
set(ase_check_includes -I${PROJECT_SOURCE_DIR}/include)
foreach(dep Eigen3::Eigen nlohmann_json::nlohmann_json)
  if(TARGET ${dep})
    get_target_property(incs ${dep} INTERFACE_INCLUDE_DIRECTORIES)
    if(incs)
      string(REGEX REPLACE "\\$<BUILD_INTERFACE:([^>]*)>" "\\1" incs "${incs}")
      string(REGEX REPLACE "\\$<INSTALL_INTERFACE:[^>]*>" "" incs "${incs}")
      foreach(i IN LISTS incs)
        # the compiler's own directories (/usr/include) must not be repeated:
        # -isystem would reorder them and break #include_next in <cmath>
        if(i AND NOT i IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES AND NOT i MATCHES "^/usr(/local)?/include/?$")
          list(APPEND ase_check_includes -isystem ${i})
        endif()
      endforeach()
    endif()
  endif()
endforeach()
# A module's umbrella (ase/<module>.hpp) is only a list of includes of that module's
# headers, each checked on its own below; the umbrella ase/ase.hpp includes every such
# list, so its check proves each path resolves. Those umbrellas are not checked again
# (each costs as much as its whole module).
file(STRINGS ${PROJECT_SOURCE_DIR}/include/ase/ase.hpp ase_umbrella_lines REGEX "^#include \"ase/[a-z_]+\.hpp\"")
set(ase_module_umbrellas "")
foreach(line IN LISTS ase_umbrella_lines)
  string(REGEX REPLACE "^#include \"(ase/[a-z_]+\.hpp)\".*" "\\1" inc "${line}")
  list(APPEND ase_module_umbrellas ${inc})
endforeach()
# A header is checked as a compiled-mode user sees it (ASE_COMPILED: declarations, templates);
# the definitions of its double-only functions are checked once, by the check of its -inl.hpp
# (which includes them whatever the mode).
set(ase_check_mode -DASE_COMPILED=1)
foreach(h IN LISTS ase_public_headers)
  # the io headers need nlohmann/json (target ase::io)
  if((h MATCHES "^ase/io/" OR h STREQUAL "ase/io.hpp") AND NOT TARGET ase::io)
    continue()
  endif()
  if(h IN_LIST ase_module_umbrellas)
    continue()
  endif()
  string(MAKE_C_IDENTIFIER "${h}" id)
  set(f ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
  set(content "#include <${h}>\n#include <${h}>  // include guard\nint ase_header_check_${id}() { return 0; }\n")
  ase_write_if_changed(${f} "${content}")
  add_test(NAME build/header/${h}
           COMMAND ${ASE_HEADER_CHECK_CXX} -std=c++20 -fsyntax-only -Wall -Wextra ${ase_check_mode}
                   ${ase_check_includes} ${f})
  set_tests_properties(build/header/${h} PROPERTIES LABELS "build;header" TIMEOUT 600)
endforeach()

# no module includes a later one (tests/layering.cmake; docs/architecture.md, "Layers")
add_test(NAME build/layering
         COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include/ase -P ${CMAKE_CURRENT_SOURCE_DIR}/layering.cmake)
set_tests_properties(build/layering PROPERTIES LABELS "build")

add_subdirectory(compiled)
add_subdirectory(consumer)
