# Consumer tests: a small project embeds ase three ways, configured and built by ctest;
# install_only installs ase the way a header-only user does (configure with tests,
# examples and benchmarks off, then `cmake --install` with no build) and builds the
# consumer against the installed package.
set(app ${CMAKE_CURRENT_SOURCE_DIR}/app)
set(work ${CMAKE_CURRENT_BINARY_DIR})
set(gen_args -G "${CMAKE_GENERATOR}" -DCMAKE_BUILD_TYPE=Release
             -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})

foreach(mode add_subdirectory fetchcontent find_package install_only)
  add_test(NAME consumer/${mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DAPP=${app} -DWORK=${work}/${mode}
            -DASE_SOURCE=${PROJECT_SOURCE_DIR} -DASE_BUILD=${CMAKE_BINARY_DIR}
            -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
  set_tests_properties(consumer/${mode} PROPERTIES LABELS "build;consumer" TIMEOUT 600)
endforeach()
