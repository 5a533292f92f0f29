# The data set the repository ships (README.md in this directory): its generator, and a
# test that regenerating it gives the shipped numbers.
ase_add_example(ase_make_free_flyer make_free_flyer.cpp)
target_link_libraries(ase_make_free_flyer PRIVATE ase::ase)
if(ASE_BUILD_TESTS)
  add_test(NAME examples/data-regenerates
           COMMAND ase_make_free_flyer --check ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/regenerated)
  set_tests_properties(examples/data-regenerates PROPERTIES LABELS "unit;examples")
endif()
