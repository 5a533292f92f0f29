# The `ase` command-line program (needs the optional ase::io target).
add_executable(ase_cli main.cpp)
set_target_properties(ase_cli PROPERTIES OUTPUT_NAME ase)
target_link_libraries(ase_cli PRIVATE ase::io)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(ase_cli PRIVATE -Wall -Wextra -Wno-unused-parameter)
endif()

# Smoke tests of the program on the example models (no external data needed).
if(ASE_BUILD_TESTS)
  # checks of the gust wiring: closed loop with the gust input, and the RMS
  # against an independent frequency-domain evaluation (gust_check.cpp)
  add_executable(ase_gust_check gust_check.cpp)
  target_link_libraries(ase_gust_check PRIVATE ase::io)
  set(ase_models ${PROJECT_SOURCE_DIR}/examples/models)
  add_test(NAME cli/typical_section_run
           COMMAND ase_cli run ${ase_models}/typical-section-2dof.json -o ${CMAKE_CURRENT_BINARY_DIR}/ts2.json
                   --plots ${CMAKE_CURRENT_BINARY_DIR}/plots-ts2 --quiet)
  add_test(NAME cli/inline_matrices_run
           COMMAND ase_cli run ${ase_models}/two-mode-inline.json -o ${CMAKE_CURRENT_BINARY_DIR}/inline.json
                   --export-state-space ${CMAKE_CURRENT_BINARY_DIR}/inline-ss.json --quiet)
  add_test(NAME cli/usage_error COMMAND ase_cli frobnicate)
  set_tests_properties(cli/usage_error PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli/invalid_model COMMAND ase_cli run ${ase_models}/broken-example.json --quiet)
  set_tests_properties(cli/invalid_model PROPERTIES WILL_FAIL TRUE)
  add_test(NAME cli/gust_loop COMMAND ase_gust_check loop)
  set(ts3 ${CMAKE_CURRENT_BINARY_DIR}/ts3-gust)
  add_test(NAME cli/gust_typical_section_3dof
           COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> -DMODEL=${ase_models}/typical-section-3dof-control.json
                   -DOUT=${ts3}.json -DSS=${ts3}-ss.json -DPLOTS=${ts3}-plots -DREL_TOL=1e-5
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_gust.cmake)
  set_tests_properties(cli/gust_typical_section_3dof PROPERTIES FIXTURES_SETUP ts3_gust)
  # RMS (Lyapunov) against the PSD integrated in the frequency domain from the
  # exported vehicle; 1e-6 relative (quadrature to 1e-11). Also cross-checked once
  # (2026-12-13) with scipy 1.10 from the same export: closed loop built in numpy,
  # Dryden filter by scipy.signal.tf2ss, scipy.linalg.solve_continuous_lyapunov:
  # pitch 0.0193023580248 (rel. diff 2.7e-14), and for typical-section-gust-loads.json
  # pitch_rate 0.00653905378645 (2.5e-13), plunge_accel 0.00427668327551 (1.6e-13).
  # Those values depend on the RFA fit, so the test recomputes the reference instead.
  add_test(NAME cli/gust_rms_independent COMMAND ase_gust_check rms ${ase_models}/typical-section-3dof-control.json
                                                 ${ts3}-ss.json ${ts3}.json 1e-6)
  set_tests_properties(cli/gust_rms_independent PROPERTIES FIXTURES_REQUIRED ts3_gust)
  # the same with section loads (7.22) and an accelerometer (gust feed-through, 7.5-7.6)
  set(tsl ${CMAKE_CURRENT_BINARY_DIR}/ts-gust-loads)
  add_test(NAME cli/gust_loads_accelerometer
           COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> -DMODEL=${ase_models}/typical-section-gust-loads.json
                   -DOUT=${tsl}.json -DSS=${tsl}-ss.json -DPLOTS=${tsl}-plots -DREL_TOL=1e-5
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_gust.cmake)
  set_tests_properties(cli/gust_loads_accelerometer PROPERTIES FIXTURES_SETUP tsl_gust)
  add_test(NAME cli/gust_loads_rms_independent COMMAND ase_gust_check rms ${ase_models}/typical-section-gust-loads.json
                                                       ${tsl}-ss.json ${tsl}.json 1e-6)
  set_tests_properties(cli/gust_loads_rms_independent PROPERTIES FIXTURES_REQUIRED tsl_gust)
  # end to end against the exact aerodynamics (Theodorsen, Sears) in the frequency
  # domain, section loads included: limited by the RFA fit (fit_error 0.025 here),
  # found 0.4-5 % (pitch 2.3 %, lift 2.7 %, accelerometer 5.2 % from the fit beyond
  # the tabulated k = 1.5); a denser low-k table halves the pitch and load differences.
  # A gross check (signs, factors, feed-through, the closed loop), hence 6e-2.
  add_test(NAME cli/gust_loads_exact_aerodynamics
           COMMAND ase_gust_check exact ${ase_models}/typical-section-gust-loads.json ${tsl}.json 6e-2)
  set_tests_properties(cli/gust_loads_exact_aerodynamics PROPERTIES FIXTURES_REQUIRED tsl_gust)
  # variants written at configure time: open loop (no gains), and above the
  # closed-loop flutter speed (status unstable, exit code 4, no numbers)
  file(READ ${ase_models}/typical-section-gust-loads.json tsl_model)
  string(REPLACE "\"gains\": [[0.0, -1.0, 0.0]]," "" tsl_open "${tsl_model}")
  string(REPLACE "\"velocity\": 1.8}" "\"velocity\": 3.0}" tsl_unstable "${tsl_model}")
  if(tsl_open STREQUAL tsl_model OR tsl_unstable STREQUAL tsl_model)
    message(FATAL_ERROR "examples/models/typical-section-gust-loads.json changed: update the test variants")
  endif()
  file(WRITE ${tsl}-open-model.json "${tsl_open}")
  file(WRITE ${tsl}-unstable-model.json "${tsl_unstable}")
  add_test(NAME cli/gust_open_loop
           COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> -DMODEL=${tsl}-open-model.json
                   -DOUT=${tsl}-open.json -DSS=${tsl}-open-ss.json -DPLOTS=${tsl}-open-plots -DREL_TOL=1e-5
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_gust.cmake)
  set_tests_properties(cli/gust_open_loop PROPERTIES FIXTURES_SETUP tsl_open_gust)
  add_test(NAME cli/gust_open_loop_rms_independent
           COMMAND ase_gust_check rms ${tsl}-open-model.json ${tsl}-open-ss.json ${tsl}-open.json 1e-6)
  set_tests_properties(cli/gust_open_loop_rms_independent PROPERTIES FIXTURES_REQUIRED tsl_open_gust)
  add_test(NAME cli/gust_unstable_status
           COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> -DMODEL=${tsl}-unstable-model.json
                   -DOUT=${tsl}-unstable.json -DSS=${tsl}-unstable-ss.json -DPLOTS=${tsl}-unstable-plots
                   -DEXPECT_STATUS=unstable -DEXPECT_RC=4 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_gust.cmake)
  set_tests_properties(cli/typical_section_run cli/inline_matrices_run cli/usage_error cli/invalid_model
                       cli/gust_loop cli/gust_typical_section_3dof cli/gust_rms_independent
                       cli/gust_loads_accelerometer cli/gust_loads_rms_independent cli/gust_loads_exact_aerodynamics
                       cli/gust_open_loop cli/gust_open_loop_rms_independent cli/gust_unstable_status
                       PROPERTIES LABELS "cli")
endif()
