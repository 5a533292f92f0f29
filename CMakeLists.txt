cmake_minimum_required(VERSION 3.21)
project(ase VERSION 0.1.0 DESCRIPTION "Aeroservoelastic modeling and analysis on Eigen (compiled library or header-only)" LANGUAGES CXX)

# PROJECT_IS_TOP_LEVEL exists from CMake 3.21 on.
#
# ase::ase is the compiled library when it is built (ASE_BUILD_COMPILED, the default) and
# the headers alone otherwise; ase::header_only is the headers alone in every build
# (docs/architecture.md, "Targets"). ASE_BUILD_COMPILED defaults to ON, also when ase is
# embedded (add_subdirectory, FetchContent), except for a top-level configure with the
# tests and the examples off, the header-only configure-and-install: there nothing is
# built, so `cmake --install` installs the headers and a header-only package. Asked for
# explicitly (-DASE_BUILD_COMPILED=ON), the library is installed once it is built; an
# install before the build stops with a message saying so (docs/tutorial.md, "Install").
# The Python module defaults to AUTO only in a top-level build of the tests or examples.
set(ase_top_level_builds OFF)
if(PROJECT_IS_TOP_LEVEL AND (NOT DEFINED ASE_BUILD_TESTS OR ASE_BUILD_TESTS OR NOT DEFINED ASE_BUILD_EXAMPLES OR ASE_BUILD_EXAMPLES))
  set(ase_top_level_builds ON)
endif()
set(ase_compiled_default ON)
if(PROJECT_IS_TOP_LEVEL AND NOT ase_top_level_builds)
  set(ase_compiled_default OFF)
endif()
if(NOT DEFINED CACHE{ASE_BUILD_COMPILED} AND NOT DEFINED ASE_BUILD_COMPILED)
  set(ASE_BUILD_COMPILED ${ase_compiled_default} CACHE BOOL
      "Build the compiled library behind ase::ase: the double-precision functions compiled once (OFF: ase::ase is header-only)")
endif()
if(ase_top_level_builds)
  set(ase_python_default AUTO)
else()
  set(ase_python_default OFF)
endif()
set(ASE_BUILD_PYTHON ${ase_python_default} CACHE STRING
    "Build the Python module ase (pybind11): AUTO (when Python 3 with numpy and pybind11 is found), ON or OFF")
set_property(CACHE ASE_BUILD_PYTHON PROPERTY STRINGS AUTO ON OFF)
option(ASE_BUILD_TESTS "Build the ase test suite" ${PROJECT_IS_TOP_LEVEL})
option(ASE_BUILD_EXAMPLES "Build the ase examples and the ase program" ${PROJECT_IS_TOP_LEVEL})
option(ASE_BUILD_BENCHMARKS "Build the ase benchmarks (Google Benchmark)" OFF)
option(ASE_INSTALL "Generate the ase install and export rules" ${PROJECT_IS_TOP_LEVEL})
option(ASE_BUILD_IO "Build the optional ase::io target (nlohmann/json model files)" ${PROJECT_IS_TOP_LEVEL})
# The LAPACK backend of the Lyapunov/Sylvester solvers is on whenever CMake finds a LAPACK
# (Debian: liblapack-dev or libopenblas-dev); -DASE_USE_LAPACK=OFF keeps ase::ase Eigen-only.
find_package(LAPACK QUIET)
option(ASE_USE_LAPACK "LAPACK backend of the Lyapunov/Sylvester solvers (links LAPACK into ase::ase; default: ON when a LAPACK is found)" ${LAPACK_FOUND})
set(ASE_SANITIZE "" CACHE STRING
    "Sanitizers for every target of this build, e.g. address,undefined (clang or g++; empty: none)")

# Sanitizers apply to everything this build compiles and links (library, tests, examples,
# the ase program), set before any target. The check preset takes the value from the
# environment variable ASE_SANITIZE, so `ASE_SANITIZE=address,undefined cmake --workflow
# --preset test` runs the README's test command under ASan + UBSan (CI does).
if(ASE_SANITIZE)
  add_compile_options(-fsanitize=${ASE_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${ASE_SANITIZE})
endif()

include(FetchContent)
include(GNUInstallDirs)

# ---- Eigen: the only dependency of the core --------------------------------
if(NOT TARGET Eigen3::Eigen)
  find_package(Eigen3 3.4 QUIET NO_MODULE)
  if(NOT Eigen3_FOUND)
    message(STATUS "ase: Eigen 3.4 not found, fetching Eigen 3.4.0")
    set(EIGEN_BUILD_TESTING OFF CACHE BOOL "" FORCE)
    set(EIGEN_BUILD_DOC OFF CACHE BOOL "" FORCE)
    set(EIGEN_BUILD_PKGCONFIG OFF CACHE BOOL "" FORCE)
    set(BUILD_TESTING_SAVED "${BUILD_TESTING}")
    set(BUILD_TESTING OFF)
    FetchContent_Declare(Eigen3
      URL https://gitlab.com/libeigen/eigen/-/archive/3.4.0/eigen-3.4.0.tar.gz
      URL_HASH SHA256=8586084f71f9bde545ee7fa6d00288b264a2b7ac3607b974e54d13e7162c1c72)
    FetchContent_MakeAvailable(Eigen3)
    set(BUILD_TESTING "${BUILD_TESTING_SAVED}")
  endif()
endif()

# ---- the headers: ase::header_only ------------------------------------------
add_library(ase_header_only INTERFACE)
add_library(ase::header_only ALIAS ase_header_only)
set_target_properties(ase_header_only PROPERTIES EXPORT_NAME header_only)
target_compile_features(ase_header_only INTERFACE cxx_std_17)
target_include_directories(ase_header_only INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ase_header_only INTERFACE Eigen3::Eigen)
find_package(Threads QUIET)
if(Threads_FOUND)
  target_link_libraries(ase_header_only INTERFACE Threads::Threads)
endif()
if(ASE_USE_LAPACK)
  find_package(LAPACK REQUIRED)
  target_link_libraries(ase_header_only INTERFACE LAPACK::LAPACK)
  target_compile_definitions(ase_header_only INTERFACE ASE_USE_LAPACK=1)
  message(STATUS "ase: LAPACK backend of the Lyapunov solvers on (ASE_USE_LAPACK=ON)")
else()
  message(STATUS "ase: Lyapunov solvers Eigen-only (ASE_USE_LAPACK=OFF)")
endif()

# Writes CONTENT to PATH unless PATH already holds it, so a re-configure does not touch
# generated sources (and rebuild what depends on them) when nothing changed.
function(ase_write_if_changed path content)
  set(old "")
  if(EXISTS ${path})
    file(READ ${path} old)
  endif()
  if(NOT old STREQUAL content)
    file(WRITE ${path} "${content}")
  endif()
endfunction()

# ---- the compiled library and ase::ase -----------------------------------------
# ase_compiled is a static library of the double-only functions (defined in the headers'
# -inl.hpp files), the explicit instantiations listed at the end of the headers of
# templates and the Eigen decompositions of core/decompositions.hpp; it defines
# ASE_COMPILED=1 for its users, whose translation units then see declarations only and
# compile none of that (docs/architecture.md, "Why the layout is what it is"). Dual
# numbers and other scalars are instantiated where used, as header-only. Users link
# ase::ase, which is this library when it is built (installed and exported as
# ase::compiled, the name ase::ase links) and ase::header_only otherwise.
#
# ASE_COMPILED_UNITY (default ON) compiles the library as one translation unit: the
# sources' ASE_INSTANTIATE_* definitions first, then their headers (a file generated
# from src/*.cpp, so it cannot drift from them). The explicit instantiations are the same;
# what is no longer repeated are the Eigen kernels and decompositions each source used to
# instantiate and optimize for itself (products, Householder, Schur, EigenSolver: most of
# the objects' code was copies; docs/performance.md has the measured cost).
# OFF: one object per source, for incremental work on one header or many cores.
option(ASE_COMPILED_UNITY "Compile the compiled libraries (ase_compiled, ase_io_compiled) as one translation unit each" ON)
# ase_add_compiled_library(TARGET UNITY_FILE SOURCES...): a static library of SOURCES, or with
# ASE_COMPILED_UNITY of UNITY_FILE, generated from them (the comment above).
function(ase_add_compiled_library target unity_file)
  set(sources ${ARGN})
  if(ASE_COMPILED_UNITY)
    set(ase_unity_defines "")
    set(ase_unity_includes "")
    foreach(src IN LISTS sources)
      file(STRINGS ${src} defs REGEX "^#define ASE_INSTANTIATE_[A-Z_]+ 1$")
      file(STRINGS ${src} incs REGEX "^#include \"ase/.+\.hpp\"$")
      list(LENGTH defs nd)
      list(LENGTH incs ni)
      if(nd GREATER 1 OR ni LESS 1)
        message(FATAL_ERROR "ase: ${src} must hold at most one '#define ASE_INSTANTIATE_<NAME> 1' "
                            "and at least one '#include \"ase/<header>.hpp\"' line (its header "
                            "and/or its -inl.hpp; found ${nd} and ${ni})")
      endif()
      if(nd EQUAL 1)
        string(APPEND ase_unity_defines "${defs}\n")
      endif()
      foreach(inc IN LISTS incs)
        string(APPEND ase_unity_includes "${inc}\n")
      endforeach()
    endforeach()
    string(CONCAT content "// generated by CMakeLists.txt from src/*.cpp (ASE_COMPILED_UNITY): every list's\n"
                          "// definitions, then the headers, so each header's list is expanded as definitions\n"
                          "${ase_unity_defines}${ase_unity_includes}")
    ase_write_if_changed(${unity_file} "${content}")
    add_library(${target} STATIC ${unity_file})
  else()
    add_library(${target} STATIC ${sources})
  endif()
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
# The definitions of the io headers that use nlohmann/json (the model reader and the results
# JSON) are compiled into ase_io_compiled, behind ase::io (cmake/ase_json.cmake), so that
# ase_compiled and its package need no nlohmann/json. The other io headers (OUTPUT4, SVG,
# files) need Eigen and the standard library only, as the core does: their definitions are
# part of ase_compiled, so a program that links ase::ase alone (the demo draws SVG) has them.
file(GLOB ase_compiled_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
set(ase_io_compiled_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/io_model.cpp
                            ${CMAKE_CURRENT_SOURCE_DIR}/src/io_results_json.cpp)
list(REMOVE_ITEM ase_compiled_sources ${ase_io_compiled_sources})
if(ASE_BUILD_COMPILED)
  ase_add_compiled_library(ase_compiled ${CMAKE_CURRENT_BINARY_DIR}/ase_compiled_unity.cpp ${ase_compiled_sources})
  add_library(ase::compiled ALIAS ase_compiled)  # the name it is exported under, also in-tree
  set_target_properties(ase_compiled PROPERTIES EXPORT_NAME compiled)
  target_link_libraries(ase_compiled PUBLIC ase_header_only)
  target_compile_definitions(ase_compiled PUBLIC ASE_COMPILED=1)
  # The Lyapunov solvers' compiled code depends on the LAPACK backend: users see its
  # extern templates only when they agree on ASE_USE_LAPACK (linalg/lyapunov.hpp).
  if(ASE_USE_LAPACK)
    target_compile_definitions(ase_compiled PUBLIC ASE_COMPILED_WITH_LAPACK=1)
  endif()
endif()
add_library(ase INTERFACE)
add_library(ase::ase ALIAS ase)
if(ASE_BUILD_COMPILED)
  target_link_libraries(ase INTERFACE ase_compiled)
else()
  target_link_libraries(ase INTERFACE ase_header_only)
endif()

# ---- optional I/O target (JSON model files, OP4 reader) ---------------------
if(ASE_BUILD_IO)
  include(cmake/ase_json.cmake)
endif()

# ---- install / export -------------------------------------------------------
if(ASE_INSTALL)
  include(CMakePackageConfigHelpers)
  set(ase_package_io OFF)  # aseConfig.cmake.in: find nlohmann_json for ase::io
  if(ASE_BUILD_IO AND ase_install_io)
    set(ase_package_io ON)
  endif()
  install(TARGETS ase ase_header_only EXPORT aseTargets)
  if(ASE_BUILD_COMPILED)
    # an install before the build would otherwise fail on a missing file with no hint
    install(CODE "if(NOT EXISTS \"$<TARGET_FILE:ase_compiled>\")
  message(FATAL_ERROR \"ase: the compiled library (ASE_BUILD_COMPILED=ON) is not built: run 'cmake --build' on this build directory before 'cmake --install', or configure with -DASE_BUILD_COMPILED=OFF for a header-only install\")
endif()")
    install(TARGETS ase_compiled EXPORT aseTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  endif()
  if(ASE_BUILD_IO AND ase_install_io)
    install(TARGETS ase_io ase_io_header_only EXPORT aseTargets)
    if(ASE_BUILD_COMPILED)
      install(CODE "if(NOT EXISTS \"$<TARGET_FILE:ase_io_compiled>\")
  message(FATAL_ERROR \"ase: the compiled io library (ASE_BUILD_COMPILED=ON, ASE_BUILD_IO=ON) is not built: run 'cmake --build' on this build directory before 'cmake --install'\")
endif()")
      install(TARGETS ase_io_compiled EXPORT aseTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    endif()
  endif()
  install(DIRECTORY include/ase DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT aseTargets NAMESPACE ase:: DESTINATION ${CMAKE_INSTALL_DATADIR}/ase/cmake)
  configure_package_config_file(cmake/aseConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/aseConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/ase/cmake)
  # header-only packages fit any architecture; one holding the compiled library does not
  set(ase_arch_independent ARCH_INDEPENDENT)
  if(ASE_BUILD_COMPILED)
    set(ase_arch_independent "")
  endif()
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/aseConfigVersion.cmake
    COMPATIBILITY SameMajorVersion ${ase_arch_independent})
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aseConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/aseConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_DATADIR}/ase/cmake)
endif()

if(PROJECT_IS_TOP_LEVEL AND ASE_BUILD_TESTS)
  include(CTest)
endif()
if(ASE_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ASE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
# `cmake --install` installs the ase program too when it was built (OPTIONAL: an install
# of a build that built other targets only skips it).
if(ASE_INSTALL AND TARGET ase_cli)
  install(TARGETS ase_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
endif()
if(ASE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
# The Python module (python/CMakeLists.txt); AUTO builds it when its dependencies are found.
if(NOT ASE_BUILD_PYTHON STREQUAL "OFF")
  add_subdirectory(python)
endif()
# The newcomer's test (label newcomer): the README and docs/tutorial.md followed from a
# fresh clone with this build's programs (after python/: it uses the module when built).
if(ASE_BUILD_TESTS)
  add_subdirectory(tests/newcomer)
endif()

# libFuzzer targets for the OP4 and JSON readers (clang only; see fuzz/CMakeLists.txt).
option(ASE_BUILD_FUZZERS "Build the libFuzzer targets of the ase::io readers (needs clang)" OFF)
if(ASE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

find_package(Doxygen QUIET)
if(PROJECT_IS_TOP_LEVEL AND DOXYGEN_FOUND)
  set(DOXYGEN_PROJECT_NAME ase)
  set(DOXYGEN_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/docs)
  set(DOXYGEN_USE_MATHJAX YES)
  set(DOXYGEN_EXTRACT_ALL NO)
  set(DOXYGEN_EXCLUDE_SYMBOLS detail)
  doxygen_add_docs(docs ${CMAKE_CURRENT_SOURCE_DIR}/include COMMENT "API reference")
endif()
