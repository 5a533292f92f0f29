# The parameter-study example (docs/scale-out.md): ase_study generates the cases and merges
# the results; run_study.sh runs one `ase run` per case with xargs -P (or GNU parallel).
add_executable(ase_study study.cpp)
target_link_libraries(ase_study PRIVATE nlohmann_json::nlohmann_json)
target_compile_features(ase_study PRIVATE cxx_std_17)

# The study end to end on the 2-DOF section: 9 cases (mass ratio x centre of gravity), two
# at a time, merged; the check reads the merged file.
if(ASE_BUILD_TESTS AND TARGET ase_cli)
  find_program(ASE_SH sh)
  find_program(ASE_XARGS xargs)
  if(ASE_SH AND ASE_XARGS)
    add_test(NAME cli/study-xargs
      COMMAND ${CMAKE_COMMAND} -DSH=${ASE_SH} -DASE=$<TARGET_FILE:ase_cli>
              -DASE_STUDY=$<TARGET_FILE:ase_study> -DSRC=${CMAKE_CURRENT_SOURCE_DIR}
              -DMODEL=${PROJECT_SOURCE_DIR}/examples/models/typical-section-2dof.json
              -DWORK=${CMAKE_CURRENT_BINARY_DIR}/study-xargs
              -P ${CMAKE_CURRENT_SOURCE_DIR}/check_study.cmake)
    set_tests_properties(cli/study-xargs PROPERTIES LABELS "cli" TIMEOUT 300)
  endif()
endif()
