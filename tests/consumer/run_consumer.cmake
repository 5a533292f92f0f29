# Configures, builds and runs the consumer app in one of three embedding modes.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(extra "")
if(MODE STREQUAL "find_package")
  # install this build (the suite's: the compiled libraries when they are built, ase::io when
  # it is) into a temporary prefix, as a user's `cmake --install` after `cmake --build` does
  set(prefix ${WORK}/prefix)
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${ASE_BUILD} --prefix ${prefix}
                  RESULT_VARIABLE rc OUTPUT_QUIET)
  if(rc)
    message(FATAL_ERROR "cmake --install of the build ${ASE_BUILD} failed")
  endif()
  foreach(f include/ase/io.hpp include/ase/io/model-inl.hpp share/ase/cmake/aseConfig.cmake)
    if(NOT EXISTS ${prefix}/${f})
      message(FATAL_ERROR "the install of ${ASE_BUILD} lacks ${f}")
    endif()
  endforeach()
  set(extra -DCMAKE_PREFIX_PATH=${prefix} -DASE_CONSUMER_COMPILED=${COMPILED} -DASE_CONSUMER_IO=${IO})
  if(SANITIZE)
    # the installed libraries are instrumented: the consumer links the sanitizers' runtime
    list(APPEND extra "-DCMAKE_CXX_FLAGS=-fsanitize=${SANITIZE}" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SANITIZE}")
  endif()
elseif(MODE STREQUAL "install_only")
  # the header-only user's install: only the three OFF switches, no build step;
  # the compiled library and the Python module are then off by default, so nothing is missing
  set(prefix ${WORK}/prefix)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${ASE_SOURCE} -B ${WORK}/ase-build -G ${GENERATOR}
                          -DCMAKE_CXX_COMPILER=${CXX} -DASE_BUILD_TESTS=OFF -DASE_BUILD_EXAMPLES=OFF
                          -DASE_BUILD_BENCHMARKS=OFF -DCMAKE_INSTALL_PREFIX=${prefix}
                  RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "configuring ase for a header-only install failed")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${WORK}/ase-build RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "cmake --install of an unbuilt header-only configuration failed")
  endif()
  foreach(f include/ase/ase.hpp include/ase/analysis/pipeline.hpp share/ase/cmake/aseConfig.cmake
            share/ase/cmake/aseTargets.cmake)
    if(NOT EXISTS ${prefix}/${f})
      message(FATAL_ERROR "the header-only install lacks ${f}")
    endif()
  endforeach()
  file(GLOB libs ${prefix}/lib*/libase_compiled*)
  if(libs)
    message(FATAL_ERROR "a header-only install holds ${libs}")
  endif()
  set(extra -DCMAKE_PREFIX_PATH=${prefix})
endif()
# the embedding is under test, not the optimizer
execute_process(COMMAND ${CMAKE_COMMAND} -S ${APP} -B ${WORK}/build -G ${GENERATOR}
                        -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release
                        "-DCMAKE_CXX_FLAGS_RELEASE=-O0 -DNDEBUG"
                        -DASE_CONSUMER_MODE=${MODE} -DASE_SOURCE=${ASE_SOURCE} ${extra}
                RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configuring the consumer (${MODE}) failed")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK}/build --target consumer_app RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "building the consumer (${MODE}) failed")
endif()
execute_process(COMMAND ${WORK}/build/consumer_app RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "${out}")
if(rc)
  message(FATAL_ERROR "running the consumer (${MODE}) failed")
endif()
