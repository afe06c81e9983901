# The fixed-rate loop (kernel/include/tasc/realtime/) and `tasc run` in real time: the ring,
# the timing histogram, the schedule, overruns, the watchdog, the RT set-up without rights,
# no allocation in the real-time cycle (allocation counter and RealtimeSanitizer).
tasc_test(test_spsc_ring tasc::kernel)
tasc_test(test_timing_stats tasc::kernel)
tasc_test(test_periodic_runner tasc::kernel)
tasc_test(test_watchdog tasc::kernel)
tasc_test(test_readiness tasc::kernel)
tasc_test(test_realtime_closed_loop tasc::loop)
tasc_test(test_realtime_no_allocation tasc::loop tasc::task::rosta)

# The tests that run real-time loops (SCHED_FIFO threads pinned to the same CPU) run one at
# a time: RESOURCE_LOCK realtime_timing, set on the discovered GoogleTest cases by an include
# file that CTest reads after the discovery files.
set(lock_file ${CMAKE_CURRENT_BINARY_DIR}/realtime_resource_lock.cmake)
file(WRITE ${lock_file} "foreach(t test_periodic_runner test_watchdog test_realtime_closed_loop test_realtime_no_allocation)
  if(DEFINED \${t}_TESTS AND NOT \"\${\${t}_TESTS}\" STREQUAL \"\")
    set_tests_properties(\${\${t}_TESTS} PROPERTIES RESOURCE_LOCK realtime_timing)
  endif()
endforeach()
")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${lock_file})

# ----- RealtimeSanitizer (clang-19) ----------------------------------------------------------
# tests/realtime/rtsan is a separate CMake project built with clang++-19 against the real
# sources and the generated RoSta task. It is built with the main build (ExternalProject)
# when clang-19 and its RealtimeSanitizer runtime are installed; the test realtime.rtsan.build
# (re)builds it through tests/support/rtsan-build.sh in any case, and FAILS when clang-19 or the runtime is
# missing (scripts/setup-debian installs clang-19 libclang-rt-19-dev).
set(rtsan_dir ${CMAKE_CURRENT_BINARY_DIR}/rtsan)
set(rtsan_generated ${PROJECT_BINARY_DIR}/tasks/tasc_generated)
find_program(TASC_CLANGXX_19 NAMES clang++-19)
set(rtsan_runtime "")
if(TASC_CLANGXX_19)
  execute_process(COMMAND ${TASC_CLANGXX_19} -print-file-name=libclang_rt.rtsan-x86_64.a
                  OUTPUT_VARIABLE rtsan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
if(TASC_CLANGXX_19 AND EXISTS "${rtsan_runtime}")
  include(ExternalProject)
  ExternalProject_Add(tasc_rtsan
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/rtsan
    BINARY_DIR ${rtsan_dir}
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${TASC_CLANGXX_19} -DCMAKE_BUILD_TYPE=RelWithDebInfo
               -DTASC_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DTASC_GENERATED_DIR=${rtsan_generated}
               -DTASC_RTSAN_RUNTIME=${rtsan_runtime}
    INSTALL_COMMAND ""
    BUILD_ALWAYS ON
    DEPENDS tasc_task_rosta)  # the generated task code
else()
  message(WARNING "tasc: clang++-19 or its RealtimeSanitizer runtime not found; the realtime.rtsan "
                  "tests will FAIL (install clang-19 libclang-rt-19-dev: scripts/setup-debian)")
endif()

add_test(NAME realtime.rtsan.build
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/support/rtsan-build.sh ${CMAKE_CURRENT_SOURCE_DIR}/rtsan ${rtsan_dir}
                 -DTASC_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DTASC_GENERATED_DIR=${rtsan_generated})
set_tests_properties(realtime.rtsan.build PROPERTIES FIXTURES_SETUP rtsan TIMEOUT 600)
set(rtsan_bin ${rtsan_dir}/tasc-rtsan-closed-loop)
# The real cycle: 2000 cycles of the RoSta closed loop in the real-time context, no violation.
tasc_cli_test(rtsan_clean_cycle zero MATCH "ran in RealtimeSanitizer's real-time context without a violation"
  COMMAND ${rtsan_bin})
# The check can fail: an allocation, or a mutex lock, in the cycle aborts it with a stack trace.
tasc_cli_test(rtsan_catches_allocation nonzero
  MATCH "Real-time violation: intercepted call to real-time unsafe function `malloc` in real-time context"
        "Stack trace" "#0 0x" "in operator new" "PeriodicRunner<.*>::loop"
  COMMAND ${rtsan_bin} --allocate-in-cycle)
tasc_cli_test(rtsan_catches_lock nonzero
  MATCH "Real-time violation: intercepted call to real-time unsafe function `pthread_mutex_lock`"
        "in std::mutex::lock" "PeriodicRunner<.*>::loop"
  COMMAND ${rtsan_bin} --lock-in-cycle)
set_tests_properties(cli.rtsan_clean_cycle cli.rtsan_catches_allocation cli.rtsan_catches_lock
                     PROPERTIES FIXTURES_REQUIRED rtsan RESOURCE_LOCK realtime_timing)

# ----- tasc run in real time ------------------------------------------------------------------
tasc_cli_test(run_realtime_text zero
  MATCH "^tasc run: task rosta, 1000 Hz, 4.0 s simulated in real time"
        "^real-time set-up: SCHED_FIFO 80: (granted|NOT granted)"
        "^schedule: period 1.00 ms \\(1000 Hz\\), 4001 periods, [0-9]+ cycles; overrun policy skip: [0-9]+ overruns, [0-9]+ missed periods"
        "^wake-up latency +min +[0-9.]+ [num]?s +median +[0-9.]+ [num]?s +p99 +[0-9.]+ [num]?s +p99.9 +[0-9.]+ [num]?s +max"
        "^compute time +min +[0-9.]+ [num]?s +median"
        "^ring: [0-9]+ records handed over, [0-9]+ dropped \\(capacity 4096\\)"
        "^watchdog: deadline 50.00 ms on each read and write, no fault"
        "rosta: converged after 4.00 s"
  COMMAND $<TARGET_FILE:tasc> run --seconds 4 --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_realtime)
tasc_cli_test(run_realtime_json zero
  MATCH "\"mode\": \"realtime\"" "\"overrun_policy\": \"skip\"" "\"periods\": 4001"
        "\"latency_ns\": \\{\"count\": [0-9]+, \"min\": [0-9]+, \"median\": [0-9]+, \"p99\": [0-9]+, \"p999\": [0-9]+, \"max\": [0-9]+"
        "\"compute_ns\": \\{\"count\": [0-9]+" "\"overruns\": [0-9]+" "\"dropped\": [0-9]+"
        "\"sched_fifo\": \\{\"requested\": true, \"granted\": (true|false)" "\"latency_histogram\": \\[\\["
  COMMAND $<TARGET_FILE:tasc> run --seconds 4 --no-plots --json --out ${CMAKE_CURRENT_BINARY_DIR}/run_realtime_json)
tasc_cli_test(run_fast zero
  MATCH "as fast as possible \\(--fast\\)" "^timing: --fast" "rosta: converged after 4.00 s \\(4001 cycles\\)"
  COMMAND $<TARGET_FILE:tasc> run --fast --seconds 4 --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_fast)
tasc_cli_test(run_fast_json zero MATCH "\"mode\": \"fast\", \"realtime\": null"
  COMMAND $<TARGET_FILE:tasc> run --fast --seconds 4 --no-plots --json --out ${CMAKE_CURRENT_BINARY_DIR}/run_fast_json)
tasc_cli_test(run_immediate zero MATCH "overrun policy immediate: [0-9]+ overruns, 0 missed periods"
  COMMAND $<TARGET_FILE:tasc> run --seconds 4 --overrun immediate --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_imm)
# A progress line on stderr every --progress seconds of simulated time (default 1), from the
# fast loop and from the real-time loop's logging thread; none with --progress 0.
tasc_cli_test(run_progress_fast zero
  MATCH "^progress: t +0.00 / 4.00 s, +[0-9]+ of 11 outputs within tolerance \\([0-9]+ seen\\)"
        "^progress: t +1.00 / 4.00 s, +[0-9]+ of 11 outputs within tolerance \\(11 seen\\), worst [a-z_.]+ at [0-9.e+-]+ x tolerance$"
        "^progress: t +4.00 / 4.00 s, +11 of 11 outputs within tolerance"
  COMMAND $<TARGET_FILE:tasc> run --fast --seconds 4 --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_progress_fast)
tasc_cli_test(run_progress_realtime zero
  MATCH "^progress: t +1.00 / 4.00 s, .*, [0-9]+ overruns" "^progress: t +4.00 / 4.00 s"
  COMMAND $<TARGET_FILE:tasc> run --seconds 4 --progress 1 --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_progress_rt)
set_tests_properties(cli.run_progress_realtime PROPERTIES RESOURCE_LOCK realtime_timing)
add_test(NAME cli.run_progress_off COMMAND bash -c
  "out=$(\"$0\" run --fast --seconds 4 --progress 0 --no-plots --out \"$1\" 2>&1) || exit 1; if printf '%s' \"$out\" | grep -q '^progress:'; then echo \"progress printed with --progress 0\"; exit 1; fi; echo none"
  $<TARGET_FILE:tasc> ${CMAKE_CURRENT_BINARY_DIR}/run_progress_off)
tasc_cli_test(run_bad_progress nonzero MATCH "--progress: must be a finite number in \\[0, 1e\\+06\\] s, got '-1'"
  COMMAND $<TARGET_FILE:tasc> run --progress -1 --no-plots)
tasc_cli_test(run_bad_overrun nonzero MATCH "--overrun"
  COMMAND $<TARGET_FILE:tasc> run --overrun sometimes --no-plots)
add_test(NAME cli.run_unprivileged COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_unprivileged.sh $<TARGET_FILE:tasc>)
set_tests_properties(cli.run_unprivileged PROPERTIES TIMEOUT 60)
set_tests_properties(cli.run_realtime_text cli.run_realtime_json cli.run_immediate cli.run_unprivileged
                     PROPERTIES RESOURCE_LOCK realtime_timing)
