# Compiled mode (ase::compiled) against header-only (ase::ase): the same probe built
# both ways must print the same bits.
if(TARGET ase::compiled)
  add_executable(probe_header_only probe.cpp)
  target_link_libraries(probe_header_only PRIVATE ase::ase)
  add_executable(probe_compiled probe.cpp)
  target_link_libraries(probe_compiled PRIVATE ase::compiled)
  add_test(NAME compiled/bit-for-bit
           COMMAND ${CMAKE_COMMAND} -DHEADER_ONLY=$<TARGET_FILE:probe_header_only>
                   -DCOMPILED=$<TARGET_FILE:probe_compiled> -DWORK=${CMAKE_CURRENT_BINARY_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/compare.cmake)
  set_tests_properties(compiled/bit-for-bit PROPERTIES LABELS "unit;compiled")
endif()
