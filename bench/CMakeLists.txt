# Benchmarks (Google Benchmark): one file per kernel family, bench/bench_*.cpp.
find_package(benchmark QUIET CONFIG)
if(NOT benchmark_FOUND)
  message(STATUS "ase: Google Benchmark not found, fetching v1.7.1")
  set(BENCHMARK_ENABLE_TESTING OFF CACHE BOOL "" FORCE)
  set(BENCHMARK_ENABLE_GTEST_TESTS OFF CACHE BOOL "" FORCE)
  FetchContent_Declare(benchmark
    URL https://github.com/google/benchmark/archive/refs/tags/v1.7.1.tar.gz
    URL_HASH SHA256=6430e4092653380d9dc4ccb45a1e2dc9259d581f4866dc0759713126056bc1d7)
  FetchContent_MakeAvailable(benchmark)
endif()

# SLICOT (Debian's libslicot-dev) is the Lyapunov baseline; linked only here.
find_library(ASE_SLICOT_LIBRARY NAMES slicot)
find_package(LAPACK QUIET)
find_package(BLAS QUIET)

file(GLOB ase_bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS ase_bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ase::ase benchmark::benchmark)
  if(name STREQUAL "bench_lyapunov" AND ASE_SLICOT_LIBRARY AND LAPACK_FOUND)
    target_link_libraries(${name} PRIVATE ${ASE_SLICOT_LIBRARY} ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})
    target_compile_definitions(${name} PRIVATE ASE_HAVE_SLICOT=1)
  endif()
  # The LAPACK backend of the Lyapunov solver is benchmarked whenever LAPACK is
  # found, also when ase::ase itself is configured with ASE_USE_LAPACK=OFF.
  if(name STREQUAL "bench_lyapunov" AND LAPACK_FOUND)
    target_link_libraries(${name} PRIVATE ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})
    target_compile_definitions(${name} PRIVATE ASE_USE_LAPACK=1)
  endif()
  # bench_pk builds its random models with the tests' generator (tests/flutter/pk_models.hpp)
  if(name STREQUAL "bench_pk")
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  endif()
  # The 410-state flutter sweep compares with LAPACK dgeev whenever LAPACK is found.
  if(name STREQUAL "bench_large" AND LAPACK_FOUND)
    target_link_libraries(${name} PRIVATE ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES})
    target_compile_definitions(${name} PRIVATE ASE_USE_LAPACK=1)
  endif()
endforeach()
