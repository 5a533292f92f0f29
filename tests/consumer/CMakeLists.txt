# Consumer tests: a small project embeds ase three ways, configured and built by ctest;
# find_package installs this build (the compiled libraries and ase::io where they are built)
# and builds the consumer against the installed package, reading a model and writing the
# results JSON through ase::io; install_only installs ase the way a header-only user does
# (configure with tests, examples and benchmarks off, then `cmake --install` with no build)
# and builds the consumer against the installed package.
set(app ${CMAKE_CURRENT_SOURCE_DIR}/app)
set(work ${CMAKE_CURRENT_BINARY_DIR})
set(gen_args -G "${CMAKE_GENERATOR}" -DCMAKE_BUILD_TYPE=Release
             -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})

# what the package of this build holds (find_package): the compiled libraries, ase::io
set(ase_consumer_compiled OFF)
if(TARGET ase_compiled)
  set(ase_consumer_compiled ON)
endif()
set(ase_consumer_io OFF)
if(TARGET ase_io AND ase_install_io)
  set(ase_consumer_io ON)
endif()
foreach(mode add_subdirectory fetchcontent find_package install_only)
  add_test(NAME consumer/${mode}
    COMMAND ${CMAKE_COMMAND} -DMODE=${mode} -DAPP=${app} -DWORK=${work}/${mode}
            -DASE_SOURCE=${PROJECT_SOURCE_DIR} -DASE_BUILD=${CMAKE_BINARY_DIR}
            -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER} -DSANITIZE=${ASE_SANITIZE}
            -DCOMPILED=${ase_consumer_compiled} -DIO=${ase_consumer_io}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)
  set_tests_properties(consumer/${mode} PROPERTIES LABELS "build;consumer" TIMEOUT 600)
endforeach()
