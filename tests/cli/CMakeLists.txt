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
# The command limits (docs/cell-config.md, limits:): by kind and per actuator.
bad_run(max_joint_velocity_nan "^--max-joint-velocity: must be a finite number in \\(0, 100\\] rad/s, got 'nan'$"
  --max-joint-velocity nan)
bad_run(max_wheel_acceleration_zero
  "^--max-wheel-acceleration: must be a finite number in \\(0, 100000\\] rad/s\\^2, got '0'$" --max-wheel-acceleration 0)
bad_run(max_velocity_huge "^--max-velocity: must be a finite number in \\(0, 100\\] rad/s, got '1e300' in 'arm\\.q1=1e300'$"
  --max-velocity arm.q1=1e300)
bad_run(max_velocity_unknown_actuator
  "^tasc: run: limits: task 'rosta' has no actuator named 'arm\\.q9' \\(known: arm\\.q1, .*, wheel\\.left, wheel\\.right\\)$"
  --seconds 0.1 --max-velocity arm.q9=0.5)
# A run within its limits: the largest command of arm.q1 in the time series is its limit.
add_test(NAME cli.run_max_velocity_holds COMMAND bash -c
  "\"$0\" run --fast --seconds 1 --log-rate 1000 --max-joint-velocity 0.2 --max-velocity arm.q1=0.01 --no-plots --out \"$1\" >/dev/null; rc=$?; [ $rc -le 1 ] || exit 1; /usr/bin/python3 -c \"import csv,sys; rows=list(csv.DictReader(open(sys.argv[1]))); m=max(abs(float(r['cmd.0'])) for r in rows); j=max(abs(float(r['cmd.%d' % k])) for r in rows for k in range(1,6)); print('max |cmd.0| =', m, ' max |cmd.1..5| =', j); sys.exit(0 if 0.0099 < m <= 0.01 * (1 + 1e-9) and j <= 0.2 * (1 + 1e-9) else 1)\" \"$1/run.csv\""
  ${tasc} ${CMAKE_CURRENT_BINARY_DIR}/run_max_velocity)
bad_run(teach_nan "^--teach: must be a finite number in \\[-1000, 1000\\] m or rad, got 'nan' in 'a\\.z=nan'$"
  --teach a.z=nan)
bad_run(uncertainty_two_values "^--uncertainty: expected a number, got '1=2' in 'workpiece\\.x=1=2'$"
  --uncertainty workpiece.x=1=2)
bad_run(uncertainty_huge "^--uncertainty: must be a finite number in \\[-0\\.5, 0\\.5\\] m or rad, got '3' in 'workpiece\\.x=3'$"
  --uncertainty workpiece.x=3)
bad_run(blackout_text "^--blackout: FROM expected a number, got 'abc' in 'b\\.u:abc:1'$" --blackout b.u:abc:1)
bad_run(blackout_backwards "^--blackout: TO must not be before FROM, got 'b\\.u:2:1'$" --blackout b.u:2:1)
bad_run(blackout_shape "^--blackout: expected NAME:FROM:TO, got 'b\\.u:1'$" --blackout b.u:1)
# --sensor-timing NAMES:RATE:LATENCY: each part named, as typed; the checks across options
# (RATE at most --rate, a measurement in two timings) by loop::validate, the names by the world.
bad_run(sensor_timing_shape "^--sensor-timing: expected NAMES:RATE:LATENCY, got 'b,c:30'$" --sensor-timing b,c:30)
bad_run(sensor_timing_rate_nan
  "^--sensor-timing: RATE must be a finite number in \\(0, 100000\\] Hz, got 'nan' in 'b,c:nan:0\\.04'$"
  --sensor-timing b,c:nan:0.04)
bad_run(sensor_timing_rate_huge
  "^--sensor-timing: RATE must be a finite number in \\(0, 100000\\] Hz, got '1e300' in 'b:1e300:0\\.04'$"
  --sensor-timing b:1e300:0.04)
bad_run(sensor_timing_rate_zero "^--sensor-timing: RATE must be a finite number in \\(0, 100000\\] Hz, got '0' in 'b:0:0'$"
  --sensor-timing b:0:0)
bad_run(sensor_timing_rate_above_control_rate
  "^tasc: run: --sensor-timing b: RATE 2000 Hz is above --rate 1000 Hz \\(a sensor is read once a cycle\\)$"
  --sensor-timing b:2000:0.01)
bad_run(sensor_timing_latency_inf
  "^--sensor-timing: LATENCY must be a finite number in \\[0, 1\\] s, got 'inf' in 'b:30:inf'$" --sensor-timing b:30:inf)
bad_run(sensor_timing_latency_negative
  "^--sensor-timing: LATENCY must be a finite number in \\[0, 1\\] s, got '-0\\.01' in 'b:30:-0\\.01'$"
  --sensor-timing b:30:-0.01)
bad_run(sensor_timing_latency_too_long
  "^--sensor-timing: LATENCY must be a finite number in \\[0, 1\\] s, got '5' in 'b:30:5'$" --sensor-timing b:30:5)
bad_run(sensor_timing_latency_text "^--sensor-timing: LATENCY expected a number, got '40ms' in 'b:30:40ms'$"
  --sensor-timing b:30:40ms)
bad_run(sensor_timing_no_names "^--sensor-timing: NAMES: no measurement name in ':30:0\\.04'$" --sensor-timing :30:0.04)
bad_run(sensor_timing_empty_name "^--sensor-timing: NAMES: an empty name in 'b,,c:30:0\\.04'$"
  --sensor-timing b,,c:30:0.04)
bad_run(sensor_timing_twice
  "^tasc: run: --sensor-timing c: 'c' is already timed by --sensor-timing b,c \\(a measurement has one sensor timing\\)$"
  --sensor-timing b,c:30:0.04 --sensor-timing c:10:0)
bad_run(sensor_timing_overlap "^tasc: run: sensor timing names measurement 'b\\.u' twice$"
  --sensor-timing b:30:0.04 --sensor-timing b.u:10:0)
bad_run(sensor_timing_unknown_name "^tasc: run: sensor timing names 'zz', which matches no measurement$"
  --sensor-timing zz:30:0.04)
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

# ----- tasc run --sensor-timing: the camera figure ------------------------------------------------
# RoSta with the camera at 30 Hz and 40 ms latency against the ideal camera, judged from the
# JSON summaries and run.csv: both converge, every output within 1.5x of the ideal's time to
# converge (+ one frame), no oscillation (docs/kernel.md; the figures in README).
add_test(NAME cli.run_sensor_timing_figure
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sensor_timing_figure.py ${tasc}
                 ${CMAKE_CURRENT_BINARY_DIR}/sensor_timing_figure)
set_tests_properties(cli.run_sensor_timing_figure PROPERTIES TIMEOUT 300)

# ----- tasc run: the measurements' health (docs/cli.md) -------------------------------------------
set(health_out ${CMAKE_CURRENT_BINARY_DIR}/health)
# A blackout of the laser from 2 s to 3 s: its interval, the share of valid cycles, the line for all.
tasc_cli_test(run_measurement_blackout zero
  MATCH "^measurement d\\.range \\(world\\.d\\.range\\): invalid 2\\.000-3\\.000 s; valid 83\\.3 % of cycles, max age 0\\.000 s$"
        "^measurement b\\.u \\(world\\.b\\.u\\): invalid 0\\.000-0\\.154 s; valid 97\\.4 % of cycles"
        "^measurements: 11 bound \\(a\\.force_z <- world\\.a\\.force_z, a\\.torque_x <- world\\.a\\.torque_x, .*, d\\.range <- world\\.d\\.range, .*\\), 3 invalid at times \\(b\\.u, b\\.v, d\\.range\\)$"
  COMMAND ${tasc} run --fast --no-plots --seconds 6 --blackout d:2:3 --out ${health_out}/blackout)
tasc_cli_test(run_measurement_blackout_json zero
  MATCH "\"measurements\": .\\{\"name\": \"a\\.force_z\", \"source\": \"world\\.a\\.force_z\""
        "\\{\"name\": \"d\\.range\", \"source\": \"world\\.d\\.range\", \"valid_cycles\": 5001, \"invalid_cycles\": 1000, \"stale_cycles\": 0, \"max_age_s\": 0\\.0, \"median_age_s\": 0\\.0, \"invalid\": \\[\\[2\\.0, 3\\.0\\]\\], \"more_intervals\": 0\\}"
  COMMAND ${tasc} run --fast --no-plots --seconds 6 --blackout d:2:3 --json --out ${health_out}/blackout_json)
# Still invalid at the end: "-end" (JSON: null); the output did not converge.
tasc_cli_test(run_measurement_invalid_at_the_end nonzero
  MATCH "^measurement d\\.range \\(world\\.d\\.range\\): invalid 5\\.000-end; valid 83\\.3 % of cycles"
        "^rosta: NOT converged"
  COMMAND ${tasc} run --fast --no-plots --seconds 6 --blackout d:5:100 --out ${health_out}/at_the_end)
tasc_cli_test(run_measurement_invalid_at_the_end_json nonzero
  MATCH "\"name\": \"d\\.range\", [^}]*\"invalid\": \\[\\[5\\.0, null\\]\\]"
  COMMAND ${tasc} run --fast --no-plots --seconds 6 --blackout d:5:100 --json --out ${health_out}/at_the_end_json)
# Nothing ever invalid: no measurement line, the line for all says so.
tasc_cli_test(run_measurement_all_valid zero
  MATCH "^measurements: 4 bound \\(a\\.force_z <- world\\.a\\.force_z, a\\.torque_x <- world\\.a\\.torque_x, a\\.torque_y <- world\\.a\\.torque_y, d\\.range <- world\\.d\\.range\\), all valid throughout$"
  COMMAND bash -c "out=$(\"$0\" run --fast --no-plots --task tripod_laser --seconds 8 --out \"$1\") || exit $?; echo \"$out\"; ! echo \"$out\" | grep -q '^measurement '"
          ${tasc} ${health_out}/all_valid)
# run.csv's last column: the kernel's stale count of the cycle (a 1 s run does not converge: its
# exit status is not the point here).
tasc_cli_test(run_csv_stale_column zero MATCH "^t,a\\.force_z,a\\.force_z\\.ref,a\\.force_z\\.valid,.*,faults,stale$"
  COMMAND bash -c "\"$0\" run --fast --no-plots --seconds 1 --out \"$1\" >/dev/null; head -1 \"$1/run.csv\""
          ${tasc} ${health_out}/csv)
# ----- tasc run: stopped by a signal (docs/cli.md "Stopping") ------------------------------------
# Real time on the built-in sim backend; the signal comes after the first progress line.
foreach(sig TERM INT)
  add_test(NAME cli.run_stop_on_sig${sig} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stop_on_signal.sh
    ${tasc} ${CMAKE_CURRENT_BINARY_DIR}/stop_${sig} ${sig})
endforeach()
# Two different signals: two of the same kind sent back to back may be merged by the kernel
# into one (a standard signal is pending at most once), which would make the test depend on
# when the handler runs.
add_test(NAME cli.run_stop_on_two_signals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stop_on_signal.sh
  ${tasc} ${CMAKE_CURRENT_BINARY_DIR}/stop_two TERM INT)
set_tests_properties(cli.run_stop_on_sigTERM cli.run_stop_on_sigINT cli.run_stop_on_two_signals
  PROPERTIES TIMEOUT 120 RESOURCE_LOCK realtime_timing)
# --stop-ramp is checked as every number; --require-rt needs the real-time loop.
bad_run(stop_ramp_negative "^--stop-ramp: must be a finite number in \\[0, 60\\] s, got '-1'$" --stop-ramp -1)
bad_run(stop_ramp_inf "^--stop-ramp: must be a finite number in \\[0, 60\\] s, got 'inf'$" --stop-ramp inf)
bad_run(require_rt_fast "^tasc: run: --require-rt needs the real-time loop \\(not --fast\\)$" --require-rt)
tasc_cli_test(run_help_exit_codes zero MATCH "^Exit status: 0 converged; 1 not converged" "4 stopped by request"
  COMMAND ${tasc} run --help)
add_test(NAME cli.run_require_rt_refused COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/require_rt_refused.sh
  ${tasc} ${CMAKE_CURRENT_BINARY_DIR}/require_rt)
set_tests_properties(cli.run_require_rt_refused PROPERTIES TIMEOUT 60)
# ----- cell files: tasc config check, tasc run --config (docs/cell-config.md) --------------------
set(cells ${PROJECT_SOURCE_DIR}/config/cells)
set(cell_files ${PROJECT_SOURCE_DIR}/tests/cell_files)
tasc_cli_test(config_check_sim_cell zero
  MATCH "^${cells}/sim-cell\\.yaml: ok \\(task rosta, 1000 Hz, hal sim, 11 measurements bound\\)$"
  COMMAND ${tasc} config check ${cells}/sim-cell.yaml)
tasc_cli_test(config_check_can_cell zero
  MATCH "can-cell\\.yaml: ok \\(task rosta, 500 Hz, hal socketcan \\(.*/config/hal/rosta-sensors\\.yaml\\), 8 measurements bound\\)$"
  "not checked: the bus \\(vcan0\\) is not opened" "not checked: sensor 'camera' \\(kind dds"
  COMMAND ${tasc} config check ${cells}/can-cell.yaml)
tasc_cli_test(config_check_json zero
  MATCH "^\\{\"file\": \".*inline-hal\\.yaml\", \"ok\": true, \"task\": \"rosta\", \"rate\": 500\\.0, \"backend\": \"sim\", \"hal\": \"inline\", \"drives\": 8, \"measurements_bound\": 8, \"not_checked\": \\[\\]\\}$"
  COMMAND ${tasc} config check --json ${cell_files}/good/inline-hal.yaml)
tasc_cli_test(config_check_json_error nonzero
  MATCH "^\\{\"file\": .*\"ok\": false, \"error\": \".*rate-inf\\.yaml:2:7: error: field 'rate': not a finite number \\(value '\\.inf'\\)\"\\}$"
  COMMAND ${tasc} config check --json ${cell_files}/bad/rate-inf.yaml)
# A bad cell is exit status 2 (as every bad input of tasc), with the file:line:column of the field.
function(bad_cell name regex)
  add_test(NAME cli.config_check_bad_${name} COMMAND bash -c
    "out=$(\"$0\" config check \"$1\" 2>&1); rc=$?; printf '%s\\n[exit status %s]\\n' \"$out\" $rc; [ $rc -eq 2 ] && printf '%s\\n' \"$out\" | grep -Eq -- \"$2\""
    ${tasc} ${cell_files}/bad/${name}.yaml "${regex}")
endfunction()
bad_cell(unknown-key "unknown-key\\.yaml:3:3: error: field 'realtime\\.priorty': unknown field \\(known: paced, priority, cpu, mlock, watchdog, overrun, require, ring_capacity\\)")
bad_cell(log-level-unknown "log-level-unknown\\.yaml:2:18: error: field 'logging\\.level'")
bad_cell(rate-inf "rate-inf\\.yaml:2:7: error: field 'rate': not a finite number \\(value '\\.inf'\\)$")
bad_cell(gain-unknown-output "gain-unknown-output\\.yaml:4:3: error: field 'gains\\.a\\.forse_z': task 'rosta' has no output named 'a\\.forse_z'")
bad_cell(hal-is-itself "hal-is-itself\\.yaml:2:6: error: field 'hal': is the cell file itself")
bad_cell(hal-is-a-directory "hal-is-a-directory\\.yaml:2:6: error: field 'hal': .*: error: cannot read the hardware configuration file: it is a directory")
bad_cell(inline-hal-unknown-key "inline-hal-unknown-key\\.yaml:5:54: error: field 'hal\\.drives\\[0\\]\\.speed': unknown field")
bad_cell(socketcan-rate "rosta-sensors\\.yaml:8:1: error: field 'canopen\\.sync_period_ms': 2 ms \\(500 Hz\\) is the control period, but the run's rate is 1000 Hz")
tasc_cli_test(config_check_missing nonzero
  MATCH "^/nonexistent/cell\\.yaml: error: cannot read the cell configuration file: No such file or directory$"
  COMMAND ${tasc} config check /nonexistent/cell.yaml)
tasc_cli_test(config_check_dev_zero nonzero
  MATCH "^/dev/zero: error: cannot read the cell configuration file: not a regular file"
  COMMAND ${tasc} config check /dev/zero)

# The shipped simulated cell runs (2 s of it: it need not converge); the file's rate and log
# rate, the command line's seconds, fast and output folder.
set(cell_out ${CMAKE_CURRENT_BINARY_DIR}/cell_out)
tasc_cli_test(run_config_sim_cell 0or1
  MATCH "^tasc run: task rosta, 1000 Hz, 2\\.0 s simulated as fast as possible \\(--fast\\)"
  "^time series: ${cell_out}/sim/run\\.csv \\(201 rows\\)$"
  COMMAND ${tasc} run --fast --config ${cells}/sim-cell.yaml --seconds 2 --no-plots --out ${cell_out}/sim)
# The options given override the file (rate 500, 0.5 s, log rate 50, inline hardware): --rate,
# --log-rate; the file's other values stay (its 0.5 s, its hardware).
tasc_cli_test(run_config_flags_override 0or1
  MATCH "^tasc run: task rosta, 250 Hz, 0\\.5 s simulated as fast as possible"
  "^hardware: .*/inline-hal\\.yaml$" "\\(14 rows\\)$"
  COMMAND ${tasc} run --config ${cell_files}/good/inline-hal.yaml --rate 250 --log-rate 25 --no-plots
          --out ${cell_out}/override)
# --hal replaces the file's hardware; --seconds its time.
tasc_cli_test(run_config_hal_override 0or1
  MATCH "^tasc run: task rosta, 500 Hz, 0\\.2 s simulated" "^hardware: ${PROJECT_SOURCE_DIR}/hal/config/sim\\.yaml$"
  "\\(11 rows\\)$"
  COMMAND ${tasc} run --config ${cell_files}/good/inline-hal.yaml --hal ${PROJECT_SOURCE_DIR}/hal/config/sim.yaml
          --seconds 0.2 --no-plots --out ${cell_out}/hal_override)
tasc_cli_test(run_config_bad nonzero MATCH "^.*rate-inf\\.yaml:2:7: error: field 'rate': not a finite number"
  COMMAND ${tasc} run --fast --config ${cell_files}/bad/rate-inf.yaml --no-plots --out ${cell_out}/bad)

# logging.level of a cell file: error hides the run's info (its progress lines on stderr); the
# command line's --log-level overrides the file.
add_test(NAME cli.run_config_log_level COMMAND bash -c
  "cd \"$2\" && err=$(\"$0\" run --config \"$1\" 2>&1 >/dev/null); printf '%s\\n' \"$err\"; [ -z \"$err\" ] || exit 1; err=$(\"$0\" run --config \"$1\" --log-level info 2>&1 >/dev/null); printf '%s\\n' \"$err\"; printf '%s\\n' \"$err\" | grep -q '^progress'"
  ${tasc} ${PROJECT_SOURCE_DIR}/tests/cell_files/good/log-level-error.yaml ${CMAKE_CURRENT_BINARY_DIR})
