# The compiled library (ase::ase when it is built) against the headers alone
# (ase::header_only): the same probe built both ways must print the same bits.
if(TARGET ase_compiled)
  add_executable(probe_header_only probe.cpp)
  target_link_libraries(probe_header_only PRIVATE ase::header_only)
  add_executable(probe_compiled probe.cpp)
  target_link_libraries(probe_compiled PRIVATE ase::ase)
  # The probes compare numbers, not memory accesses: under ASE_SANITIZE they are compiled
  # without instrumentation (the sanitized suite runs the same functions), which halves
  # their build. They still
  # link the sanitizer runtime, which the instrumented library objects need. Instrumentation
  # does not change floating-point results (no reassociation, contraction decided per source
  # expression), so the bits compared are those of the uninstrumented build.
  if(ASE_SANITIZE)
    target_compile_options(probe_header_only PRIVATE -fno-sanitize=all)
    target_compile_options(probe_compiled PRIVATE -fno-sanitize=all)
  endif()
  add_test(NAME compiled/bit-for-bit
           COMMAND ${CMAKE_COMMAND} -DHEADER_ONLY=$<TARGET_FILE:probe_header_only>
                   -DCOMPILED=$<TARGET_FILE:probe_compiled> -DWORK=${CMAKE_CURRENT_BINARY_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/compare.cmake)
  set_tests_properties(compiled/bit-for-bit PROPERTIES LABELS "unit;compiled")
endif()
