# The command line's input checks (docs/cli.md): every numeric option is parsed strictly and
# checked against its documented range, the message names the option and the value as typed;
# an unknown command or option is named; `tasc --version`. Each case is rejected at parse
# time, before anything runs.
set(out ${CMAKE_CURRENT_BINARY_DIR}/bad)
set(tasc $<TARGET_FILE:tasc>)

# ----- unknown words and --version -----------------------------------------------------------
tasc_cli_test(unknown_command nonzero
  MATCH "^tasc: unknown command 'nosuchcommand' \\(commands: task, run" COMMAND ${tasc} nosuchcommand)
tasc_cli_test(unknown_flag nonzero MATCH "^tasc: unknown option '--no-such-flag'" COMMAND ${tasc} --no-such-flag)
tasc_cli_test(unknown_flag_before_command nonzero MATCH "^tasc: unknown option '--no-such-flag'"
  COMMAND ${tasc} --no-such-flag task list)
tasc_cli_test(unknown_task_command nonzero
  MATCH "^tasc task: unknown command 'nosuch' \\(commands: list, info, check, observability\\)"
  COMMAND ${tasc} task nosuch)
tasc_cli_test(unexpected_argument nonzero MATCH "^tasc task list: unexpected argument 'extra'"
  COMMAND ${tasc} task list extra)
tasc_cli_test(missing_command nonzero MATCH "^tasc: a command is required \\(commands: task, run" COMMAND ${tasc})
tasc_cli_test(missing_task_command nonzero MATCH "^tasc task: a command is required \\(commands: list, info"
  COMMAND ${tasc} task)
string(REPLACE "." "\\." version_regex "${PROJECT_VERSION}")
tasc_cli_test(version zero MATCH "^tasc ${version_regex} \\(git ([0-9a-f]{12}(-dirty)?|unknown)\\)$"
  COMMAND ${tasc} --version)
# ...and the same text heads the run summary and is its JSON's "version".
tasc_cli_test(run_summary_version zero MATCH "^tasc ${version_regex} \\(git ([0-9a-f]{12}(-dirty)?|unknown)\\)$"
  COMMAND ${tasc} run --fast --no-plots --task tripod_laser --seconds 6 --rate 500 --out ${CMAKE_CURRENT_BINARY_DIR}/version_run_text)
tasc_cli_test(run_summary_json_version zero
  MATCH "^\\{\"version\": \"tasc ${version_regex} \\(git ([0-9a-f]{12}(-dirty)?|unknown)\\)\", \"task\": \"tripod_laser\""
  COMMAND ${tasc} run --fast --no-plots --json --task tripod_laser --seconds 6 --rate 500 --out ${CMAKE_CURRENT_BINARY_DIR}/version_run)
# The commit is the source tree's own HEAD (when it is a git checkout)...
add_test(NAME cli.version_is_the_source_commit COMMAND bash -c
  "want=unknown; if top=$(git -C \"$1\" rev-parse --show-toplevel 2>/dev/null) && [ \"$(realpath \"$top\")\" = \"$(realpath \"$1\")\" ]; then want=$(git -C \"$1\" rev-parse --short=12 HEAD); fi; got=$(\"$0\" --version) || exit 1; echo \"$got (want $want)\"; case \"$got\" in *\"(git $want)\"|*\"(git $want-dirty)\") exit 0;; esac; exit 1"
  ${tasc} ${PROJECT_SOURCE_DIR})
# ...and "unknown" for a source without git (a tarball), also one unpacked inside another repository.
add_test(NAME cli.version_without_git COMMAND bash -c
  "rm -rf \"$1\" && mkdir -p \"$1/src\" && cmake -DSOURCE_DIR=\"$1/src\" -DOUTPUT=\"$1/version.hpp\" -DVERSION=9.8.7 -P \"$0\" && cat \"$1/version.hpp\" && grep -q '#define TASC_GIT_COMMIT \"unknown\"' \"$1/version.hpp\" && grep -q '#define TASC_VERSION_STRING \"9.8.7\"' \"$1/version.hpp\""
  ${PROJECT_SOURCE_DIR}/kernel/loop/version.cmake ${CMAKE_CURRENT_BINARY_DIR}/version_without_git)

# ----- tasc run: every numeric option ----------------------------------------------------------
# name, expected message (regex), arguments
function(bad_run name regex)
  tasc_cli_test(run_bad_${name} nonzero MATCH "${regex}" COMMAND ${tasc} run --fast --no-plots --out ${out} ${ARGN})
endfunction()
bad_run(seconds_huge "^--seconds: must be a finite number in \\(0, 1e\\+06\\] s, got '1e9'$" --seconds 1e9)
bad_run(seconds_inf "^--seconds: must be a finite number in \\(0, 1e\\+06\\] s, got 'inf'$" --seconds inf)
bad_run(seconds_zero "^--seconds: must be a finite number in \\(0, 1e\\+06\\] s, got '0'$" --seconds 0)
bad_run(seconds_text "^--seconds: expected a number, got '20s'$" --seconds 20s)
bad_run(rate_huge "^--rate: must be a finite number in \\[1, 100000\\] Hz, got '1e9'$" --rate 1e9)
bad_run(rate_inf "^--rate: must be a finite number in \\[1, 100000\\] Hz, got 'inf'$" --rate inf)
bad_run(log_rate_nan "^--log-rate: must be a finite number in \\(0, 100000\\] Hz, got 'nan'$" --log-rate nan)
bad_run(log_rate_above_rate "^tasc: run: --log-rate 2000 Hz is above --rate 1000 Hz$" --log-rate 2000)
bad_run(watchdog_huge "^--watchdog: must be a finite number in \\[0, 10\\] s, got '1e9'$" --watchdog 1e9)
bad_run(progress_nan "^--progress: must be a finite number in \\[0, 1e\\+06\\] s, got 'nan'$" --progress nan)
bad_run(noise_nan "^--noise: must be a finite number in \\[0, 100\\] output tolerances, got 'nan'$" --noise nan)
bad_run(disturbance_inf "^--disturbance: must be a finite number in \\[0, 0\\.5\\] m or rad, got 'inf'$"
  --disturbance inf)
bad_run(seed_negative "^--seed: expected an unsigned integer in \\[0, 18446744073709551615\\], got '-1'$" --seed -1)
# An empty value (CMake would drop an empty argument; bash passes it).
add_test(NAME cli.run_bad_seed_empty COMMAND bash -c "exec bash \"$0\" nonzero \"^--seed: expected an unsigned integer in .*, got ''$\" -- \"$1\" run --fast --no-plots --seed ''"
  ${run_and_match} ${tasc})
bad_run(gain_nan "^--gain: must be a finite number in \\[0, 10000\\] 1/s, got 'nan' in 'a\\.force_z=nan'$"
  --gain a.force_z=nan)
bad_run(gain_no_value "^--gain: expected NAME=VALUE, got 'a\\.force_z'$" --gain a.force_z)
bad_run(teach_nan "^--teach: must be a finite number in \\[-1000, 1000\\] m or rad, got 'nan' in 'a\\.z=nan'$"
  --teach a.z=nan)
bad_run(uncertainty_two_values "^--uncertainty: expected a number, got '1=2' in 'workpiece\\.x=1=2'$"
  --uncertainty workpiece.x=1=2)
bad_run(uncertainty_huge "^--uncertainty: must be a finite number in \\[-0\\.5, 0\\.5\\] m or rad, got '3' in 'workpiece\\.x=3'$"
  --uncertainty workpiece.x=3)
bad_run(blackout_text "^--blackout: FROM expected a number, got 'abc' in 'b\\.u:abc:1'$" --blackout b.u:abc:1)
bad_run(blackout_backwards "^--blackout: TO must not be before FROM, got 'b\\.u:2:1'$" --blackout b.u:2:1)
bad_run(blackout_shape "^--blackout: expected NAME:FROM:TO, got 'b\\.u:1'$" --blackout b.u:1)
bad_run(priority_text "^--priority: expected an integer, got '1e9'$" --priority 1e9)
bad_run(cpu_range "^--cpu: must be an integer in \\[-1, 4095\\], got '5000'$" --cpu 5000)
bad_run(ring_capacity_range "^--ring-capacity: must be an integer in \\[2, 16777216\\] records, got '1'$"
  --ring-capacity 1)
# The products that size the run and its time series (memory): named with both options.
bad_run(too_many_rows
  "^tasc: run: --seconds 3000 x --log-rate 100 Hz = 300000 rows of the time series, at most 250000 \\(lower the log rate\\)$"
  --seconds 3000)
bad_run(too_many_cycles "^tasc: run: --seconds 1e\\+06 x --rate 100000 Hz = 1e\\+11 cycles, at most 1e\\+09$"
  --seconds 1e6 --rate 1e5 --log-rate 0.1)
bad_run(dds_gain_max_nan "^--dds-gain-max: must be a finite number in \\[0, 10000\\] 1/s, got 'nan'$"
  --dds-gain-max nan)
bad_run(dds_diagnostics_period_inf
  "^--dds-diagnostics-period: must be a finite number in \\[0\\.001, 3600\\] s, got 'inf'$"
  --dds-diagnostics-period inf)
bad_run(domain_range "^--domain: must be an integer in \\[0, 232\\], got '300'$" --domain 300)
# A run ends when its cycles are done, whatever the watchdog deadline (it used to wait out a
# long deadline at the end: 10 s after a 0.05 s run). 8 s of margin for a 0.05 s run.
tasc_cli_test(run_ends_before_a_long_watchdog_deadline nonzero
  MATCH "^watchdog: deadline 10\\.00 s on each read and write, no fault$" "rosta: NOT converged after 0\\.05 s"
  COMMAND timeout 8 ${tasc} run --seconds 0.05 --watchdog 10 --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_long_watchdog)
set_tests_properties(cli.run_ends_before_a_long_watchdog_deadline PROPERTIES RESOURCE_LOCK realtime_timing)

# ----- tasc run --hal: the file itself ---------------------------------------------------------------
tasc_cli_test(run_hal_directory nonzero
  MATCH "^tasc: /: error: cannot read the hardware configuration file: it is a directory$"
  COMMAND ${tasc} run --hal / --fast --no-plots --out ${out})
tasc_cli_test(run_hal_device nonzero
  MATCH "^tasc: /dev/zero: error: cannot read the hardware configuration file: not a regular file"
  COMMAND ${tasc} run --hal /dev/zero --fast --no-plots --out ${out})
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/list_key.yaml "backend: sim\n[a, b]: 1\ndrives:\n  - {node_id: 1}\n")
tasc_cli_test(run_hal_list_key nonzero
  MATCH "^tasc: .*list_key\\.yaml:2:1: error: a key is a list, expected a name$"
  COMMAND ${tasc} run --hal ${CMAKE_CURRENT_BINARY_DIR}/list_key.yaml --fast --no-plots --out ${out})

# ----- tasc task -----------------------------------------------------------------------------------
add_test(NAME cli.task_check_seed_empty COMMAND bash -c "exec bash \"$0\" nonzero \"^--seed: expected an unsigned integer in .*, got ''$\" -- \"$1\" task check rosta --seed ''"
  ${run_and_match} ${tasc})
tasc_cli_test(task_check_points_range nonzero MATCH "^--points: must be an integer in \\[1, 1000000\\], got '2000000'$"
  COMMAND ${tasc} task check rosta --points 2000000)
tasc_cli_test(task_observability_tolerance_nan nonzero
  MATCH "^--tolerance: must be a finite number in \\(0, 1\\], got 'nan'$"
  COMMAND ${tasc} task observability rosta --tolerance nan)
# --tolerance decides the rank (it was printed, but the rank used 1e-6 whatever it said):
# RoSta's workpiece has singular values 2.04e3 20 19.6 5.71 5.68 0.565.
tasc_cli_test(task_observability_tolerance_used zero
  MATCH "tolerance 0\\.5 x largest singular value" "^rank 1 of 6: 5 direction\\(s\\) not observable"
  COMMAND ${tasc} task observability rosta --tolerance 0.5)
tasc_cli_test(task_observability_default_tolerance zero MATCH "^rank 6 of 6: every direction is observable"
  COMMAND ${tasc} task observability rosta)

# ----- the run's log: --log-level on stderr, and to the journal under systemd ---------------------
add_test(NAME cli.log_levels COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/log_test.py ${tasc}
                                     ${CMAKE_CURRENT_BINARY_DIR}/log_levels)
# A fake journald in a private mount namespace (root); exit 77 = skipped, and it says so loudly.
add_test(NAME cli.log_journal COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/log_test.py --journal ${tasc}
                                      ${CMAKE_CURRENT_BINARY_DIR}/log_journal)
set_tests_properties(cli.log_levels cli.log_journal PROPERTIES TIMEOUT 120)
set_tests_properties(cli.log_journal PROPERTIES SKIP_RETURN_CODE 77)

# ----- tasc doctor ---------------------------------------------------------------------------------
add_test(NAME cli.doctor_verdicts_and_can_truth COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/doctor_test.py ${tasc})
tasc_cli_test(doctor_rate_nan nonzero MATCH "^--rate: must be a finite number in \\[1, 100000\\] Hz, got 'nan'$"
  COMMAND ${tasc} doctor --rate nan)
tasc_cli_test(doctor_latency_seconds_huge nonzero MATCH "^--latency-seconds: must be a finite number in \\(0, 600\\] s, got '1e300'$"
  COMMAND ${tasc} doctor --latency-seconds 1e300)
tasc_cli_test(doctor_priority_range nonzero MATCH "^--priority: must be an integer in \\[0, 99\\], got '100'$"
  COMMAND ${tasc} doctor --priority 100)

# ----- tasc monitor, tasc set ------------------------------------------------------------------------
tasc_cli_test(monitor_timeout_nan nonzero MATCH "^--timeout: must be a finite number in \\[0, 1e\\+06\\] s, got 'nan'$"
  COMMAND ${tasc} monitor --timeout nan --count 1)
tasc_cli_test(monitor_refresh_inf nonzero MATCH "^--refresh: must be a finite number in \\[0, 3600\\] s, got 'inf'$"
  COMMAND ${tasc} monitor --refresh inf --count 1)
tasc_cli_test(monitor_count_range nonzero
  MATCH "^--count: must be an integer in \\[0, 10000000\\] states, got '1000000000000'$"
  COMMAND ${tasc} monitor --latency --count 1000000000000)
tasc_cli_test(set_timeout_nan nonzero MATCH "^--timeout: must be a finite number in \\(0, 1e\\+06\\] s, got 'nan'$"
  COMMAND ${tasc} set --timeout nan --gain a.force_z=1)
tasc_cli_test(set_value_shape nonzero MATCH "^--gain: expected a number, got '1=2' in 'a\\.force_z=1=2'$"
  COMMAND ${tasc} set --timeout 1 --gain a.force_z=1=2)
