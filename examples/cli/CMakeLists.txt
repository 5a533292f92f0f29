# The `ase` command-line program (needs the optional ase::io target).
ase_add_example(ase_cli main.cpp)
set_target_properties(ase_cli PROPERTIES OUTPUT_NAME ase)
target_link_libraries(ase_cli PRIVATE ase::io ase::ase)
# `ase optimize` (optimize.cpp, the design loop) when NLopt is found
find_package(NLopt QUIET CONFIG)
if(TARGET NLopt::nlopt)
  target_sources(ase_cli PRIVATE optimize.cpp)
  target_link_libraries(ase_cli PRIVATE NLopt::nlopt)
  target_compile_definitions(ase_cli PRIVATE ASE_CLI_OPTIMIZE=1)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(ase_cli PRIVATE -Wall -Wextra -Wno-unused-parameter)
endif()
# the exact rational models of the end-to-end timing at many modes (docs/performance.md)
ase_add_example(ase_make_rational make_rational.cpp)
target_link_libraries(ase_make_rational PRIVATE ase::io ase::ase)

# Smoke tests of the program on the example models (no external data needed).
if(ASE_BUILD_TESTS)
  # checks of the gust wiring: closed loop with the gust input, and the RMS
  # against an independent frequency-domain evaluation (gust_check.cpp)
  ase_add_example(ase_gust_check gust_check.cpp)
  target_link_libraries(ase_gust_check PRIVATE ase::io ase::ase)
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
  # the program's closed loop (flutter sweep, gust loop) on ill-posed loops: status
  # ill_posed, never swept, never the open loop (closed_loop_check.cpp)
  ase_add_example(ase_closed_loop_check closed_loop_check.cpp)
  target_link_libraries(ase_closed_loop_check PRIVATE ase::io ase::ase)
  add_test(NAME cli/closed_loop_ill_posed COMMAND ase_closed_loop_check)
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
  # ---- reliability: hostile and careless input, output failures ----
  # Each runs the program once through check_run.cmake (exit code, standard error,
  # values in the results); the hostile models are written here at configure time.
  # List items in ARGS, EXPECT_STDERR and CHECKS are separated by '|' (ctest would
  # split a ';' into separate arguments).
  set(hdir ${CMAKE_CURRENT_BINARY_DIR}/hostile)
  file(MAKE_DIRECTORY ${hdir})
  file(READ ${ase_models}/two-mode-inline.json two_mode)
  # negative stiffness: unstable at every velocity (open loop)
  string(JSON neg SET "${two_mode}" structure Khh "[[-1.0, 0.0], [0.0, 4.0]]")
  string(JSON neg REMOVE "${neg}" gains)
  string(JSON neg REMOVE "${neg}" margins)
  file(WRITE ${hdir}/negative-stiffness.json "${neg}")
  # an unstable compensator in the loop: the closed loop is unstable from the first velocity
  string(JSON comp SET "${two_mode}" control
         "[{\"name\": \"comp\", \"inputs\": [\"q2dot\"], \"outputs\": [\"u\"], \"A\": [[0.5]], \"B\": [[1]], \"C\": [[1]], \"D\": [[0]]}]")
  string(JSON comp SET "${comp}" gains "[[0.05]]")
  string(JSON comp REMOVE "${comp}" margins)
  string(JSON comp SET "${comp}" flutter "{\"required_velocity\": 2.0}")
  file(WRITE ${hdir}/unstable-compensator.json "${comp}")
  # an OUTPUT4 file of ~600 bytes whose eight headers claim 8192 x 8192 complex matrices
  set(bomb "")
  foreach(i RANGE 1 8)
    string(APPEND bomb "    8192    8192       2       4QHH     1P,3E23.16\n    8193       1       1\n 1.0000000000000000E+00\n")
  endforeach()
  file(WRITE ${hdir}/bomb.op4 "${bomb}")
  file(WRITE ${hdir}/bomb.json "{\"structure\": {\"Mhh\": [[1]], \"Khh\": [[1]]},
    \"aero\": {\"k\": [0, 0.5], \"semichord\": 1, \"op4\": {\"file\": \"bomb.op4\", \"name\": \"QHH\"}},
    \"flight\": {\"velocities\": [1, 2], \"density\": 1}}\n")
  # a plot directory where the plot file name is taken by a directory
  file(MAKE_DIRECTORY ${hdir}/plots-blocked/rfa-fit.svg)
  file(WRITE ${hdir}/plain-file "not a directory\n")
  set(run_check -P ${CMAKE_CURRENT_SOURCE_DIR}/check_run.cmake)
  set(ts2 ${ase_models}/typical-section-2dof.json)
  file(READ ${ts2} ts2_text)
  set(cli_reliability_tests "")
  macro(cli_check name)
    add_test(NAME cli/${name} COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> ${ARGN} ${run_check})
    list(APPEND cli_reliability_tests cli/${name})
  endmacro()
  cli_check(unstable_from_first_velocity "-DARGS=flutter|${hdir}/negative-stiffness.json|-o|${hdir}/neg.json|--quiet"
            -DEXPECT_RC=4 -DOUT=${hdir}/neg.json
            "-DEXPECT_STDERR=warning: model.structure.Khh: negative stiffness|flutter.open_loop: status unstable: unstable from the first velocity 0.5 to the end of the sweep|flutter.pk: status unstable: unstable from the first velocity 0.5 to the end of the sweep [(]1 unstable mode[)]"
            "-DCHECKS=flutter.open_loop.status=unstable|flutter.open_loop.unstable_at_first_velocity.velocity=0.5|flutter.pk.status=unstable|flutter.pk.unstable_at_first_velocity.modes.0.mode=0|exit_code=4")
  cli_check(unstable_compensator_violates_requirement
            "-DARGS=flutter|${hdir}/unstable-compensator.json|-o|${hdir}/comp.json|--quiet" -DEXPECT_RC=6
            -DOUT=${hdir}/comp.json "-DEXPECT_STDERR=flutter.requirement: not met [(]closed loop[)]: unstable from the first velocity 0.5"
            "-DCHECKS=flutter.closed_loop.status=unstable|flutter.requirement.met=OFF|flutter.requirement.unstable_velocity_range.0=0.5")
  cli_check(gust_without_gust_section "-DARGS=gust|${ts2}|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=invalid input: model: 'ase gust' needs a \"gust\" section")
  cli_check(margins_without_requests "-DARGS=margins|${ts2}|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=invalid input: model: 'ase margins' needs margin requests")
  cli_check(device_as_model "-DARGS=run|/dev/zero|--quiet" -DEXPECT_RC=3 "-DEXPECT_STDERR='/dev/zero' is a character device")
  cli_check(directory_as_model "-DARGS=run|${ase_models}|--quiet" -DEXPECT_RC=3 "-DEXPECT_STDERR=is a directory. expected a regular file")
  cli_check(op4_bomb "-DARGS=fit|${hdir}/bomb.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.aero.op4.file: reading the OUTPUT4 file .bomb.op4. [(]first referenced here.*: ase::io::read_op4: .*bomb.op4: line 1: matrix 'QHH': size 8192 x 8192 .*is not backed by the file")
  cli_check(plot_write_fails "-DARGS=fit|${ts2}|-o|${hdir}/blocked.json|--plots|${hdir}/plots-blocked|--quiet" -DEXPECT_RC=5
            "-DEXPECT_STDERR=ase: ase::io::svg::write: cannot open '.*rfa-fit.svg' for writing: Is a directory")
  cli_check(plot_directory_is_a_file "-DARGS=fit|${ts2}|-o|${hdir}/pf.json|--plots|${hdir}/plain-file|--quiet" -DEXPECT_RC=5
            "-DEXPECT_STDERR=cannot create the plot directory")
  if(EXISTS /dev/full)
    cli_check(stdout_full "-DARGS=fit|${ts2}|--quiet" -DSTDOUT_FILE=/dev/full -DEXPECT_RC=5
              "-DEXPECT_STDERR=writing the results to standard output failed: No space left on device")
    cli_check(results_file_full "-DARGS=fit|${ts2}|-o|/dev/full|--quiet" -DEXPECT_RC=5
              "-DEXPECT_STDERR=writing '/dev/full' failed: No space left on device")
  endif()
  cli_check(velocity_without_export "-DARGS=fit|${ts2}|--velocity|2" -DEXPECT_RC=2 "-DEXPECT_STDERR=--export-state-space, which is missing")
  # (with flutter validation: checked for the most states it may try, 2 nh + max_lags = 12)
  cli_check(sweep_memory_limit "-DARGS=flutter|${ts2}|--max-sweep-memory|1e-6|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=the open-loop sweep of 41 points with 12 states would hold .* GiB.*--max-sweep-memory")
  # progress: not on a terminal, one line per phase, begun when it starts and completed with its time
  cli_check(progress_lines "-DARGS=flutter|${ts2}|-o|${hdir}/progress.json" -DEXPECT_RC=0
            "-DEXPECT_STDERR=ase: reading model [.][.][.] done, [0-9.]+ s\n|ase: fitting the aerodynamics [(]minimum_state[)] [.][.][.] [0-9]+ iterations, error [0-9.e-]+, [0-9.]+ s\n|ase: model: p-k and the validated state space [.][.][.]\nase:   p-k: 41 velocities\nase:   attempt: the model.s rfa fit, 4 lags, uniform: [^\n]+\nase:   attempt: 2 lags, uniform: accepted\nase: model: p-k and the validated state space: validated, 2 aerodynamic states, [0-9.]+ s\n")
  # p-k on the tabulated data next to the state space (flutter.pk); the exact
  # (k-method, Theodorsen) flutter speed of this section is 2.18391 b omega_alpha
  cli_check(pk_in_results "-DARGS=flutter|${ts2}|-o|${hdir}/pk.json|--quiet" -DEXPECT_RC=0 -DOUT=${hdir}/pk.json
            "-DCHECKS=flutter.pk.status=ok|flutter.pk.loop=open|flutter.pk.first_flutter_velocity>2.18|flutter.pk.first_flutter_velocity<2.19|flutter.pk.comparison.relative_difference<0.001|flutter.pk.comparison.relative_difference>-0.001")
  # ---- flutter validation: the default state-space answer checked against p-k ----
  # typical section: validated with the fewest states, the state space equals p-k to round-off
  cli_check(validation_default "-DARGS=flutter|${ts2}|-o|${hdir}/val.json|--quiet" -DEXPECT_RC=0 -DOUT=${hdir}/val.json
            "-DCHECKS=flutter.validation.status=ok|flutter.validation.validated=ON|flutter.validation.fit.aero_states=2|flutter.validation.speed_difference<1e-9|flutter.validation.speed_difference>-1e-9|flutter.validation.crossings.0.spurious=OFF|flutter.validation.crossings.0.matched=ON|flutter.crossings.0.spurious=OFF|flutter.open_loop.first_flutter_velocity>2.1839|flutter.open_loop.first_flutter_velocity<2.1840")
  # switched off: the "rfa" fit (4 lags, roots from k_max) is swept unchecked, -0.32 % off p-k here
  string(JSON ts2_text_off SET "${ts2_text}" flutter "{\"validation\": false}")
  file(WRITE ${hdir}/validation-off.json "${ts2_text_off}")
  cli_check(validation_off "-DARGS=flutter|${hdir}/validation-off.json|-o|${hdir}/valoff.json|--quiet" -DEXPECT_RC=0
            -DOUT=${hdir}/valoff.json
            "-DCHECKS=flutter.validation.status=off|flutter.validation.validated=OFF|flutter.pk.comparison.relative_difference<-0.003|flutter.pk.comparison.relative_difference>-0.0035")
  # tolerances that cannot be met (one lag, no match at the flutter k, 1e-9): not_converged, best attempt, exit 4
  string(JSON ts2_text_tight SET "${ts2_text}" flutter
         "{\"validation\": {\"min_lags\": 1, \"max_lags\": 1, \"match_at_flutter\": false, \"optimize_roots\": false, \"speed_tolerance\": 1e-9}}")
  file(WRITE ${hdir}/validation-tight.json "${ts2_text_tight}")
  cli_check(validation_not_met "-DARGS=flutter|${hdir}/validation-tight.json|-o|${hdir}/valtight.json|--quiet" -DEXPECT_RC=4
            -DOUT=${hdir}/valtight.json "-DEXPECT_STDERR=flutter.validation: status not_converged: not validated: no fit with 1..1 lags met the tolerances"
            "-DCHECKS=flutter.validation.status=not_converged|flutter.validation.validated=OFF|flutter.validation.attempts.0.accepted=OFF|exit_code=4")
  string(JSON ts2_text_bad SET "${ts2_text}" flutter "{\"validation\": {\"min_lags\": 4, \"max_lags\": 2}}")
  file(WRITE ${hdir}/validation-bad.json "${ts2_text_bad}")
  cli_check(validation_bad_range "-DARGS=flutter|${hdir}/validation-bad.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.flutter.validation.max_lags: expected max_lags >= min_lags = 4, found 2")
  # the NASTRAN-like hard case: a free-free wing (rigid plunge and pitch, two uncoupled modes
  # with round-off Q terms, 15 k = 0.001..10, no k = 0) from a two-Mach OUTPUT4 QHH list, one
  # Mach number picked by occurrences. Exact (k-method) flutter 165.77 m/s, p-k 165.79 m/s.
  # Exit code 4: p-k reports the short-period root not converged at 33.3 m/s (a documented
  # limit, docs/flutter.md) and the model's own fit needs more than 50 iterations.
  ase_add_example(ase_make_free_free make_free_free.cpp)
  target_link_libraries(ase_make_free_free PRIVATE ase::io ase::ase)
  add_test(NAME cli/free_free_data COMMAND ase_make_free_free ${hdir})
  set_tests_properties(cli/free_free_data PROPERTIES FIXTURES_SETUP free_free_data)
  list(APPEND cli_reliability_tests cli/free_free_data)
  # exit 0: every p-k root converges (Newton), the roots beyond the table and the model's own
  # unused fit are warnings, the answer is validated
  cli_check(free_free_validated "-DARGS=flutter|${hdir}/free-free-wing.json|-o|${hdir}/ff.json" -DEXPECT_RC=0
            -DOUT=${hdir}/ff.json "-DEXPECT_STDERR=ase: warning: flutter.pk: mode [0-9]+: k up to"
            "-DCHECKS=sizes.nh=10|sizes.k=15|rfa.steady_k=0.001|flutter.validation.status=ok|flutter.validation.validated=ON|flutter.open_loop.status=ok|flutter.open_loop.first_flutter_velocity>165.6|flutter.open_loop.first_flutter_velocity<166.0|flutter.validation.speed_difference<0.001|flutter.validation.speed_difference>-0.001|flutter.validation.frequency_difference<0.005|flutter.validation.frequency_difference>-0.005|flutter.validation.fit.aero_states<9|flutter.validation.root_loci.compared=ON|flutter.pk.status=ok|state_space_model.validated=ON")
  cli_check(free_free_second_mach "-DARGS=flutter|${hdir}/free-free-wing-m05.json|-o|${hdir}/ff5.json|--quiet" -DEXPECT_RC=0
            -DOUT=${hdir}/ff5.json
            "-DCHECKS=sizes.k=15|flutter.validation.status=ok|flutter.validation.root_loci.compared=ON|flutter.open_loop.first_flutter_velocity>150|flutter.open_loop.first_flutter_velocity<165|flutter.validation.speed_difference<0.001|flutter.validation.speed_difference>-0.001")
  # the gust RMS of a free-free wing (rigid plunge = mode 4, pitch = mode 5; 12 k from 0.001,
  # no k = 0): with gust.rigid_body the reduction (7.23)-(7.24) removes the zero roots; without
  # it the fitted data leave a slow, nearly neutral rigid-body pair in the RMS, and a warning
  # names gust.rigid_body.
  # The design variable's step is 0.05: the tip acceleration's RMS is accurate to about 1e-5
  # relative, too noisy for central differences at the default 1e-3; even at 0.05 they differ
  # from the analytic value by 2-4 % from build to build (0.1 here; the tight checks are in
  # tests/analysis/test_pipeline.cpp and tests/gust)
  cli_check(free_free_gust_reduced "-DARGS=gust|${hdir}/free-free-gust.json|-o|${hdir}/ffg.json|--quiet" -DEXPECT_RC=0
            -DOUT=${hdir}/ffg.json
            "-DCHECKS=gust.status=ok|gust.rigid_body_reduction.zero_root_eliminated=ON|gust.rigid_body_reduction.deleted_states.0=4|gust.outputs.0.name=pitch_rate|gust.outputs.0.rms>0|gust.outputs.1.rms>0|gust.sensitivities.0.status=ok|gust.sensitivities.0.check.max_relative_difference<0.1")
  # Without the reduction the RMS holds the nearly neutral rigid-body roots, and its
  # sensitivity is not checked by central differences: the check differs from the analytic
  # value by about 1.0 relative, so it is status not_converged and the exit code 4, never
  # status ok with exit 0
  cli_check(free_free_gust_unreduced "-DARGS=gust|${hdir}/free-free-gust-unreduced.json|-o|${hdir}/ffgu.json|--quiet"
            -DEXPECT_RC=4 -DOUT=${hdir}/ffgu.json
            "-DEXPECT_STDERR=ase: gust: warning: the structure has 2 rigid-body mode.*gust.rigid_body|gust.sensitivities.bending_stiffness..check: status not_converged"
            "-DCHECKS=gust.status=ok|gust.rigid_body_modes=2|gust.slowest_root<0.1|gust.sensitivities.0.check.status=not_converged|gust.sensitivities.0.check.max_relative_difference>0.1")
  set_tests_properties(cli/free_free_validated cli/free_free_second_mach cli/free_free_gust_reduced
                       cli/free_free_gust_unreduced PROPERTIES FIXTURES_REQUIRED free_free_data)
  # the two longest tests of the suite (the whole free-free pipeline): a high COST makes
  # ctest -j start them early instead of last, where one would leave a core idle at the end
  set_tests_properties(cli/free_free_validated cli/free_free_second_mach PROPERTIES COST 100)
  # the smallest exact rational model of the end-to-end timing (ase_make_rational; the 100-mode
  # one is timed by hand, docs/performance.md "p-k, end to end"): written, read from OUTPUT4,
  # validated with the defaults, exit 0, flutter inside the sweep (33.1 m/s at 4 modes)
  add_test(NAME cli/rational_data COMMAND ase_make_rational ${hdir} 4)
  set_tests_properties(cli/rational_data PROPERTIES FIXTURES_SETUP rational_data)
  list(APPEND cli_reliability_tests cli/rational_data)
  cli_check(rational_validated "-DARGS=flutter|${hdir}/rational-4.json|-o|${hdir}/rational-4-out.json|--quiet"
            -DEXPECT_RC=0 -DOUT=${hdir}/rational-4-out.json
            "-DCHECKS=sizes.nh=4|sizes.k=20|flutter.validation.status=ok|flutter.validation.validated=ON|flutter.pk.status=ok|flutter.open_loop.first_flutter_velocity>33|flutter.open_loop.first_flutter_velocity<33.3")
  set_tests_properties(cli/rational_validated PROPERTIES FIXTURES_REQUIRED rational_data)
  # an exact rational model of 40 modes with two divergences inside the sweep (17.3 and 26.9 m/s)
  # and its true lag roots as the model's rfa: with the defaults both divergences are found at
  # the exact speed by the state space and by p-k (1e-8), the flutter onset between them agrees,
  # the fit validates with every p-k root matched (root_loci.within) and the program exits 0
  add_test(NAME cli/rational_40_data COMMAND ase_make_rational ${hdir} 40 0.05 17.3 26.9)
  set_tests_properties(cli/rational_40_data PROPERTIES FIXTURES_SETUP rational_40_data)
  list(APPEND cli_reliability_tests cli/rational_40_data)
  cli_check(rational_40_divergences "-DARGS=flutter|${hdir}/rational-40.json|-o|${hdir}/rational-40-out.json|--quiet"
            -DEXPECT_RC=0 -DOUT=${hdir}/rational-40-out.json
            "-DCHECKS=sizes.nh=40|flutter.validation.validated=ON|flutter.validation.root_loci.within=ON|flutter.pk.status=ok|flutter.crossings.0.kind=divergence|flutter.crossings.0.velocity>17.2999998|flutter.crossings.0.velocity<17.3000002|flutter.crossings.1.kind=flutter|flutter.crossings.2.kind=divergence|flutter.crossings.2.velocity>26.8999997|flutter.crossings.2.velocity<26.9000003|flutter.pk.crossings.0.kind=divergence|flutter.pk.crossings.0.velocity>17.2999998|flutter.pk.crossings.0.velocity<17.3000002|flutter.pk.crossings.2.kind=divergence|flutter.pk.crossings.2.velocity>26.8999997|flutter.pk.crossings.2.velocity<26.9000003")
  set_tests_properties(cli/rational_40_divergences PROPERTIES FIXTURES_REQUIRED rational_40_data)
  # the shared BAH wing (NASTRAN HA145B, ../shared/data): within 0.2 % of p-k with <= 8 states
  if(EXISTS ${PROJECT_SOURCE_DIR}/../shared/data/bah-wing-ha145b.op4)
    cli_check(bah_wing_validated "-DARGS=flutter|${ase_models}/bah-wing.json|-o|${hdir}/bah.json|--quiet" -DEXPECT_RC=0
              -DOUT=${hdir}/bah.json
              "-DCHECKS=flutter.validation.status=ok|flutter.validation.validated=ON|flutter.pk.comparison.relative_difference<0.002|flutter.pk.comparison.relative_difference>-0.002|flutter.open_loop.first_flutter_velocity>12870|flutter.open_loop.first_flutter_velocity<12895|flutter.validation.fit.aero_states<9")
  endif()
  # margins: a phase crossover where the loop is negative real is no gain margin (T < 0,
  # positive feedback with the critical point +1): margin false, gain_margin_db null;
  # the crossing at omega = 0 is flagged (the loop opened at the displacement sensor, T(0) < 0)
  cli_check(margin_negative_real_not_a_margin "-DARGS=margins|${ase_models}/two-mode-inline.json|-o|${hdir}/mneg.json|--quiet"
            -DEXPECT_RC=0 -DOUT=${hdir}/mneg.json
            "-DCHECKS=margins.0.crossings.2.value<0|margins.0.crossings.2.margin=OFF|margins.0.crossings.2.gain_margin_db=|margins.0.crossings.1.margin=ON|margins.0.gain_margin_db.upper_crossing=1")
  string(JSON zero SET "${two_mode}" gains "[[0.05, 0.0]]")
  string(JSON zero SET "${zero}" margins "[{\"gain\": [0, 0], \"velocity\": 1.0}]")
  file(WRITE ${hdir}/margin-at-zero.json "${zero}")
  cli_check(margin_phase_crossing_at_zero "-DARGS=margins|${hdir}/margin-at-zero.json|-o|${hdir}/mzero.json|--quiet"
            -DEXPECT_RC=0 -DOUT=${hdir}/mzero.json
            "-DCHECKS=margins.0.crossings.0.at_zero=ON|margins.0.crossings.0.omega<1e-300|margins.0.crossings.0.omega>-1e-300|margins.0.crossings.0.value<0|margins.0.crossings.0.margin=OFF|margins.0.crossings.0.gain_margin_db=|margins.0.gain_margin_db.upper_crossing=2|margins.0.crossings.2.margin=ON")
  # MIMO singular-value margins next to the SISO ones: one actuator, so the loop broken at
  # the plant input is the SISO loop opened at gain (0, 1) (the other gain is 0); its
  # sigma_min = min |1 - T(i omega)| is at most |1 - T| at each SISO phase crossover
  # (1 - 0.14364 = 0.85636) and the guaranteed upper gain margin at most the SISO one (16.8545 dB)
  string(JSON mimo SET "${two_mode}" margins "[{\"gain\": [0, 1], \"velocity\": 1.0}, {\"type\": \"mimo\", \"velocity\": 1.0}]")
  file(WRITE ${hdir}/mimo-margins.json "${mimo}")
  cli_check(margins_mimo "-DARGS=margins|${hdir}/mimo-margins.json|-o|${hdir}/mimo.json|--quiet"
            -DEXPECT_RC=0 -DOUT=${hdir}/mimo.json
            "-DCHECKS=margins.0.type=siso|margins.1.type=mimo|margins.1.status=ok|margins.1.input.return_difference.sigma_min>0|margins.1.input.return_difference.sigma_min<0.85637|margins.1.input.guaranteed.gain_margin_db.upper>0|margins.1.input.guaranteed.gain_margin_db.upper<16.8545|margins.1.output.return_difference.sigma_min>0")
  string(JSON mimo_bad SET "${two_mode}" margins "[{\"type\": \"mimo\", \"gain\": [0, 1], \"velocity\": 1.0}]")
  file(WRITE ${hdir}/mimo-with-gain.json "${mimo_bad}")
  cli_check(margins_mimo_with_gain "-DARGS=margins|${hdir}/mimo-with-gain.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.margins.0..gain: a .mimo. request breaks every loop at once and takes no .gain.")
  # the exported state space carries the section-load rows of the gust results (their RMS
  # from the export is checked in the frequency domain by cli/gust_loads_rms_independent)
  cli_check(export_has_load_rows
            "-DARGS=gust|${ase_models}/typical-section-gust-loads.json|-o|${hdir}/loads.json|--export-state-space|${hdir}/loads-ss.json|--quiet"
            -DEXPECT_RC=0 -DOUT=${hdir}/loads.json
            "-DCHECKS=state_space.load_outputs=2|state_space.outputs=5")
  # --threads: the flutter sweeps in parallel give the same results file byte for byte
  add_test(NAME cli/threads_identical_results
           COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> -DMODEL=${ase_models}/typical-section-3dof-control.json
                   -DOUT=${hdir}/threads -P ${CMAKE_CURRENT_SOURCE_DIR}/check_threads.cmake)
  list(APPEND cli_reliability_tests cli/threads_identical_results)
  # no shell: a hostile --plots name creates that directory and runs nothing
  add_test(NAME cli/plots_path_no_shell
           COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> -DMODEL=${ts2} -DBASE=${hdir}/plots-hostile
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_plots_path.cmake)
  list(APPEND cli_reliability_tests cli/plots_path_no_shell)
  # ---- reliability: no requirement passed unchecked, no wrong
  # answer with exit 0, no torn file, nothing raw on the terminal ----
  # the sweep ends below the required velocity (the section flutters at 2.18):
  # not verified, exit 6, the covered range in the results
  string(JSON r_short SET "${ts2_text}" flight velocities "[0.2, 1, 1.5, 2.0]")
  string(JSON r_short SET "${r_short}" flutter "{\"required_velocity\": 2.5}")
  file(WRITE ${hdir}/requirement-short-sweep.json "${r_short}")
  cli_check(requirement_sweep_ends_below "-DARGS=flutter|${hdir}/requirement-short-sweep.json|-o|${hdir}/rshort.json|--quiet"
            -DEXPECT_RC=6 -DOUT=${hdir}/rshort.json
            "-DEXPECT_STDERR=flutter.requirement: not verified [(]open loop[)]: the sweep covers 0.2 to 2, stable throughout"
            "-DCHECKS=flutter.requirement.status=not_verified|flutter.requirement.met=|flutter.requirement.covered_velocity_range.0<0.21|flutter.requirement.covered_velocity_range.1>1.99|flutter.requirement.covered_velocity_range.1<2.01|exit_code=6")
  # ... and the same sweep with a requirement it covers: met (onset 2.18 above 2.0 is beyond the sweep, stable to 2.0)
  string(JSON r_cov SET "${r_short}" flutter "{\"required_velocity\": 1.8}")
  file(WRITE ${hdir}/requirement-covered.json "${r_cov}")
  cli_check(requirement_covered_met "-DARGS=flutter|${hdir}/requirement-covered.json|-o|${hdir}/rcov.json|--quiet"
            -DEXPECT_RC=0 -DOUT=${hdir}/rcov.json "-DCHECKS=flutter.requirement.status=met|flutter.requirement.met=ON")
  # the shipped example: onset 2.18 above the required 2.0, inside the sweep: met
  cli_check(requirement_met_example "-DARGS=flutter|${ts2}|-o|${hdir}/rmet.json|--quiet" -DEXPECT_RC=0 -DOUT=${hdir}/rmet.json
            "-DCHECKS=flutter.requirement.status=met|flutter.requirement.met=ON|flutter.requirement.covered_velocity_range.1>2.99")
  # unstable at V = 0 (negative stiffness), required velocity below the first sweep velocity 0.5
  string(JSON r_neg SET "${neg}" flutter "{\"required_velocity\": 0.3}")
  file(WRITE ${hdir}/requirement-below-first.json "${r_neg}")
  cli_check(requirement_below_first_velocity "-DARGS=flutter|${hdir}/requirement-below-first.json|-o|${hdir}/rneg.json|--quiet"
            -DEXPECT_RC=6 -DOUT=${hdir}/rneg.json
            "-DEXPECT_STDERR=flutter.requirement: not verified [(]open loop[)]: the sweep covers 0.5 to .*unstable from its first velocity 0.5"
            "-DCHECKS=flutter.requirement.status=not_verified|flutter.requirement.met=|exit_code=6")
  # gust.rigid_body.delete_modes on an elastic mode (plunge of the 3-DOF section)
  file(READ ${ase_models}/typical-section-3dof-control.json ts3_text)
  string(JSON ts3_del SET "${ts3_text}" gust rigid_body "{\"delete_modes\": [0]}")
  file(WRITE ${hdir}/delete-elastic-mode.json "${ts3_del}")
  cli_check(delete_elastic_mode "-DARGS=gust|${hdir}/delete-elastic-mode.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.gust.rigid_body.delete_modes.0. .*mode 0 has structural stiffness")
  # a design-variable step that makes the differences round-off (1e-300) or not derivatives (1e300)
  foreach(st 1e-300 1e300)
    string(JSON ts3_step SET "${ts3_text}" design_variables 0 step "${st}")
    file(WRITE ${hdir}/step-${st}.json "${ts3_step}")
    cli_check(design_step_${st} "-DARGS=run|${hdir}/step-${st}.json|--quiet" -DEXPECT_RC=3
              "-DEXPECT_STDERR=design_variables.0..step. ..pitch_stiffness.. = .* perturbs the structure by .*expected between 1e-10 and 0.25")
  endforeach()
  string(JSON ts3_asym SET "${ts3_text}" design_variables 0 dK "[[0, 0.1], [0, 0.1]]")
  file(WRITE ${hdir}/asymmetric-dK.json "${ts3_asym}")
  cli_check(design_asymmetric_dK "-DARGS=run|${hdir}/asymmetric-dK.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.design_variables.0..dK: expected a symmetric matrix")
  # one file for two outputs, an output over the model, an output option twice
  cli_check(one_path_two_outputs "-DARGS=run|${ts2}|-o|${hdir}/same.json|--export-state-space|${hdir}/./same.json|--quiet"
            -DEXPECT_RC=2 "-DEXPECT_STDERR=are one file: one output would replace the other")
  cli_check(output_over_model "-DARGS=fit|${ts2}|-o|${ase_models}/../models/typical-section-2dof.json|--quiet"
            -DEXPECT_RC=2 "-DEXPECT_STDERR=is the model file")
  cli_check(output_twice "-DARGS=fit|${ts2}|-o|${hdir}/a.json|-o|${hdir}/b.json|--quiet" -DEXPECT_RC=2
            "-DEXPECT_STDERR=option -o given twice")
  # standard output a closed pipe: exit 5 with a message, not SIGPIPE (141)
  # (closed_pipe.cpp runs it with standard output a pipe without a reader)
  add_executable(ase_closed_pipe closed_pipe.cpp)
  add_test(NAME cli/closed_pipe COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> -DPIPE=$<TARGET_FILE:ase_closed_pipe>
           -DMODEL=${ts2} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_pipe.cmake)
  list(APPEND cli_reliability_tests cli/closed_pipe)
  # control characters from the model never reach the terminal raw
  string(REPLACE "\"format\": \"ase-model-1\","
         "\"format\": \"ase-model-1\", \"\\u001b[2K\\r ase: all analyses ok, exit 0 \\u001b[8m\": 1," esc_model "${ts2_text}")
  file(WRITE ${hdir}/escape-key.json "${esc_model}")
  cli_check(escape_in_message "-DARGS=run|${hdir}/escape-key.json|--quiet" -DEXPECT_RC=3 -DREJECT_CONTROL=ON
            "-DEXPECT_STDERR=model..x1B.2K.x0D ase: all analyses ok, exit 0 .x1B.8m: unknown key")
  # magnitudes refused where they are read, naming their key; command-line numbers
  string(JSON tiny_v SET "${ts2_text}" flight velocities "[1e-300, 2e-300]")
  file(WRITE ${hdir}/tiny-velocities.json "${tiny_v}")
  cli_check(tiny_velocities "-DARGS=flutter|${hdir}/tiny-velocities.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.flight.velocities.0.: expected a velocity between 1e-30 and 1e.30, found 1e-300")
  string(JSON big_b SET "${ts2_text}" structure typical_section semichord 1e300)
  file(WRITE ${hdir}/huge-semichord.json "${big_b}")
  cli_check(huge_semichord "-DARGS=flutter|${hdir}/huge-semichord.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.structure.typical_section.semichord: expected a semichord between")
  string(JSON big_rms SET "${ts3_text}" gust rms 1e300)
  file(WRITE ${hdir}/huge-gust-rms.json "${big_rms}")
  cli_check(huge_gust_rms "-DARGS=gust|${hdir}/huge-gust-rms.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.gust.rms: expected a gust RMS between")
  string(JSON big_k SET "${ts2_text}" aero k "[0, 0.5, 1e300]")
  file(WRITE ${hdir}/huge-k.json "${big_k}")
  cli_check(huge_reduced_frequency "-DARGS=fit|${hdir}/huge-k.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.aero.k.2.: expected a reduced frequency between 0 and 10000")
  cli_check(velocity_inf "-DARGS=run|${ts2}|--export-state-space|${hdir}/vinf.json|--velocity|inf" -DEXPECT_RC=2
            "-DEXPECT_STDERR=--velocity expects a decimal number")
  cli_check(threads_hex "-DARGS=run|${ts2}|--max-sweep-memory|0x10" -DEXPECT_RC=2
            "-DEXPECT_STDERR=--max-sweep-memory expects a positive number of GiB, found '0x10'")
  cli_check(help_after_command "-DARGS=run|--help" -DEXPECT_RC=0)
  # small silent accepts are errors
  string(JSON desc SET "${ts2_text}" description 42)
  file(WRITE ${hdir}/description-number.json "${desc}")
  cli_check(description_not_string "-DARGS=fit|${hdir}/description-number.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.description: expected a string, found 42")
  string(JSON no_an SET "${ts2_text}" analyses "[]")
  file(WRITE ${hdir}/analyses-empty.json "${no_an}")
  cli_check(analyses_empty "-DARGS=run|${hdir}/analyses-empty.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.analyses: expected at least one of fit, flutter, margins, gust")
  string(JSON no_out SET "${ts3_text}" gust outputs "[]")
  file(WRITE ${hdir}/gust-outputs-empty.json "${no_out}")
  cli_check(gust_outputs_empty "-DARGS=gust|${hdir}/gust-outputs-empty.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.gust.outputs: expected at least one output name")
  string(JSON dup_dv SET "${ts3_text}" design_variables 1 "{\"name\": \"pitch_stiffness\", \"dK\": [[1, 0], [0, 0]]}")
  file(WRITE ${hdir}/duplicate-design-variable.json "${dup_dv}")
  cli_check(duplicate_design_variable "-DARGS=run|${hdir}/duplicate-design-variable.json|--quiet" -DEXPECT_RC=3
            "-DEXPECT_STDERR=model.design_variables.1..name: duplicate design-variable name")
  set_tests_properties(${cli_reliability_tests} PROPERTIES LABELS "cli")

  set_tests_properties(cli/typical_section_run cli/inline_matrices_run cli/usage_error cli/invalid_model
                       cli/gust_loop cli/closed_loop_ill_posed cli/gust_typical_section_3dof cli/gust_rms_independent
                       cli/gust_loads_accelerometer cli/gust_loads_rms_independent cli/gust_loads_exact_aerodynamics
                       cli/gust_open_loop cli/gust_open_loop_rms_independent cli/gust_unstable_status
                       PROPERTIES LABELS "cli")
endif()

# `ase optimize` on the worked example of docs/design.md: exit 0 is a converged, feasible design
if(ASE_BUILD_TESTS AND TARGET NLopt::nlopt)
  add_test(NAME cli/optimize_typical_section
           COMMAND ase_cli optimize ${PROJECT_SOURCE_DIR}/examples/design/typical-section-design.json
                   -o ${CMAKE_CURRENT_BINARY_DIR}/design.json --plots ${CMAKE_CURRENT_BINARY_DIR}/plots-design --quiet)
  # A control-element entry as a design variable (docs/model-format.md, "design"): the worked
  # example with a first-order filter on each sensor between the sensors and the gains, the
  # rate filter's pole the third variable; then the reader's refusals of a bad element, matrix
  # and entry.
  set(ddir ${CMAKE_CURRENT_BINARY_DIR}/design-control)
  file(MAKE_DIRECTORY ${ddir})
  file(READ ${PROJECT_SOURCE_DIR}/examples/design/typical-section-design.json ds_text)
  string(JSON ds_ctl SET "${ds_text}" control
         "[{\"name\": \"comp\", \"inputs\": [\"pitch\", \"pitch_rate\"], \"outputs\": [\"pitch_c\", \"rate_c\"], \"A\": [[-20, 0], [0, -15]], \"B\": [[20, 0], [0, 15]], \"C\": [[1, 0], [0, 1]], \"D\": [[0, 0], [0, 0]]}]")
  string(JSON ds_ctl SET "${ds_ctl}" design variables 2
         "{\"name\": \"rate_pole\", \"kind\": \"control\", \"element\": \"comp\", \"matrix\": \"A\", \"entry\": [1, 1], \"initial\": -15, \"lower\": -30, \"upper\": -5}")
  file(WRITE ${ddir}/control-variable.json "${ds_ctl}")
  set(opt_check -P ${CMAKE_CURRENT_SOURCE_DIR}/check_run.cmake)
  add_test(NAME cli/optimize_control_variable
           COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> "-DARGS=optimize|${ddir}/control-variable.json|-o|${ddir}/out.json|--quiet"
                   -DEXPECT_RC=0 -DOUT=${ddir}/out.json
                   "-DCHECKS=design.outcome=optimal|design.variables.2.name=rate_pole|design.variables.2.kind=control|design.variables.2.final>-30.000001|design.variables.2.final<-4.999999"
                   ${opt_check})
  # design_refusal(NAME KEY VALUE STDERR): variable 2 with KEY set to VALUE, refused with exit 3
  function(design_refusal name key value stderr)
    string(JSON bad SET "${ds_ctl}" design variables 2 ${key} "${value}")
    file(WRITE ${ddir}/${name}.json "${bad}")
    add_test(NAME cli/optimize_control_${name}
             COMMAND ${CMAKE_COMMAND} -DASE=$<TARGET_FILE:ase_cli> "-DARGS=optimize|${ddir}/${name}.json|--quiet" -DEXPECT_RC=3
                     "-DEXPECT_STDERR=model.design.variables.2..${key}: ${stderr}" ${opt_check})
  endfunction()
  design_refusal(unknown_element element "\"nope\"" "expected the name of a control element [(]\"comp\"[)]; found \"nope\"")
  design_refusal(bad_matrix matrix "\"E\"" "expected one of A, B, C, D; found \"E\"")
  design_refusal(entry_outside entry "[2, 0]" "expected an entry of the 2 x 2 matrix A of control element \"comp\"; found .2, 0.")
  set_tests_properties(cli/optimize_typical_section cli/optimize_control_variable cli/optimize_control_unknown_element
                       cli/optimize_control_bad_matrix cli/optimize_control_entry_outside PROPERTIES LABELS "cli")
endif()
