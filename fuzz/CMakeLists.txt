# libFuzzer targets for the OUTPUT4 and JSON model readers (ASE_BUILD_FUZZERS=ON).
# They need clang with the libFuzzer runtime, e.g.
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DASE_BUILD_FUZZERS=ON \
#         -DASE_BUILD_TESTS=OFF -DASE_BUILD_EXAMPLES=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build-fuzz --target fuzz_op4 fuzz_model
#   build-fuzz/fuzz/fuzz_op4 -max_total_time=60 fuzz/corpus/op4
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(WARNING "ase: ASE_BUILD_FUZZERS needs clang (libFuzzer); found ${CMAKE_CXX_COMPILER_ID}: fuzzers skipped")
  return()
endif()
if(NOT TARGET ase::io)
  message(WARNING "ase: ASE_BUILD_FUZZERS needs the ase::io target (ASE_BUILD_IO=ON): fuzzers skipped")
  return()
endif()
foreach(name op4 model)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  # the headers with their definitions, so that the readers are compiled with the fuzzer's
  # instrumentation (ase::io is the uninstrumented compiled library where it is built)
  target_link_libraries(fuzz_${name} PRIVATE ase::io_header_only)
  target_compile_options(fuzz_${name} PRIVATE -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
