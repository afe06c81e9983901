# Hardware-in-the-loop tests: static binaries run inside a QEMU VM (Debian's own kernel,
# vcan0) by run-vm.sh, because the host kernel has no CAN. See README.md here.
set(hil_run ${CMAKE_CURRENT_SOURCE_DIR}/run-vm.sh)
set(hil_match ${PROJECT_SOURCE_DIR}/tests/cli/run_and_match.sh)

# tasc_hil_static(target): the guest has no libc, so every guest binary links statically.
function(tasc_hil_static target)
  target_link_options(${target} PRIVATE -static)
  tasc_warnings(${target})
endfunction()

# tasc_hil_test(<name> TIMEOUT <s> COMMAND run-vm.sh-arguments...): one VM per test. The
# VMs take a lock so they do not compete with each other for the (few) host cores.
function(tasc_hil_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "TIMEOUT" "COMMAND")
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 300)
  endif()
  add_test(NAME hil.${name} COMMAND ${arg_COMMAND})
  set_tests_properties(hil.${name} PROPERTIES TIMEOUT ${arg_TIMEOUT} LABELS hil RESOURCE_LOCK tasc_hil_vm)
endfunction()

add_executable(tasc-hil-vcan-smoke vcan_smoke.cpp)
target_compile_features(tasc-hil-vcan-smoke PRIVATE cxx_std_20)
tasc_hil_static(tasc-hil-vcan-smoke)

tasc_hil_test(vcan_smoke COMMAND bash ${hil_run} --timeout 180
  --bin $<TARGET_FILE:tasc-hil-vcan-smoke> -- /bin/tasc-hil-vcan-smoke)

# ----- the runner must fail loudly -----------------------------------------------------------
# The guest command's exit status comes back (7), not just "non-zero".
tasc_hil_test(selftest_guest_fails COMMAND bash ${hil_match} nonzero
  "TASC-HIL-RESULT: 7" "guest exit status 7" -- bash ${hil_run} --timeout 180 -- sh -c "exit 7")
# The guest powers off before the result marker.
tasc_hil_test(selftest_no_marker COMMAND bash ${hil_match} nonzero
  "no 'TASC-HIL-RESULT' marker" -- bash ${hil_run} --timeout 180 -- poweroff -f)
# The guest kernel panics (sysrq crash).
tasc_hil_test(selftest_panic COMMAND bash ${hil_match} nonzero
  "guest kernel panic" -- bash ${hil_run} --timeout 180 -- sh -c "echo c >/proc/sysrq-trigger; sleep 60")
# The guest hangs.
tasc_hil_test(selftest_timeout COMMAND bash ${hil_match} nonzero
  "timed out after 25 s" -- bash ${hil_run} --timeout 25 -- sleep 600)
# A dynamically linked binary is refused before booting (the guest has no libc).
tasc_hil_test(selftest_dynamic_bin COMMAND bash ${hil_match} nonzero
  "is dynamically linked" -- bash ${hil_run} --bin /bin/true -- /bin/true)

# A dynamically linked binary runs with --dyn-bin (its shared libraries copied in): Cyclone
# DDS in the guest, ping/pong over its loopback. The round-trip line ("size 12 mean") comes
# only from a ping that a pong answered.
tasc_hil_test(dds_in_guest COMMAND bash ${hil_match} zero
  "size 12 mean [0-9.]+us" "TASC-HIL-RESULT: 0" -- bash ${hil_run} --timeout 180
  --dyn-bin /usr/bin/ddsperf --bin ${CMAKE_CURRENT_SOURCE_DIR}/dds-guest.sh -- dds-guest.sh)

# ----- CANopen master against the simulated cart (hal/tools) ----------------------------------
# tasc-simcart-static (8 simulated CiA 402 drives) in the background and the master-side
# client tasc-canopen-hil-static in the VM, bus timing of canopen-vm.yaml (100 Hz SYNC: what
# the emulated machine sustains; README.md). RUN_SERIAL: its timing checks need the host
# cores to themselves. Registered only if hal/ defines both static targets.
if(TARGET tasc-simcart-static AND TARGET tasc-canopen-hil-static)
  tasc_hil_test(canopen TIMEOUT 400 COMMAND bash ${hil_run} --timeout 300
    --bin $<TARGET_FILE:tasc-simcart-static> --bin $<TARGET_FILE:tasc-canopen-hil-static>
    --bin ${CMAKE_CURRENT_SOURCE_DIR}/canopen-guest.sh
    --file ${CMAKE_CURRENT_SOURCE_DIR}/canopen-vm.yaml:/hil/canopen.yaml
    -- canopen-guest.sh /hil/canopen.yaml --realtime --slack-ms 50 --sync-tolerance 0.5 --sync-outliers 0.25)
  set_tests_properties(hil.canopen PROPERTIES RUN_SERIAL TRUE)
else()
  message(STATUS "hil.canopen not registered: hal/ has no tasc-simcart-static and tasc-canopen-hil-static")
endif()

# ----- issue 16: described drives over real vcan ---------------------------------------------
# canopen-guest.sh with described-vm.yaml: joint1 in cyclic synchronous position mode with the
# test drive's EDS and an SDO init list, joint2 in torque mode, joint3 configured by its DCF;
# tasc-simcart plays them from the same files (access and ranges enforced), the client checks
# bring-up, cyclic motion and every fault reaction as hil.canopen does.
if(TARGET tasc-simcart-static AND TARGET tasc-canopen-hil-static)
  set(hil_eds ${PROJECT_SOURCE_DIR}/tests/hal/eds)
  tasc_hil_test(canopen_described TIMEOUT 400 COMMAND bash ${hil_match} zero
    "PASS sdo configuration: 25 expedited writes" "PASS cyclic motion over the bus" "PASS tasc-canopen-hil: 0 failed"
    -- bash ${hil_run} --timeout 300
    --bin $<TARGET_FILE:tasc-simcart-static> --bin $<TARGET_FILE:tasc-canopen-hil-static>
    --bin ${CMAKE_CURRENT_SOURCE_DIR}/canopen-guest.sh
    --file ${CMAKE_CURRENT_SOURCE_DIR}/described-vm.yaml:/hil/described.yaml
    --file ${hil_eds}/cia402_drive.eds:/hal/eds/cia402_drive.eds
    --file ${hil_eds}/cia402_drive_node3.dcf:/hal/eds/cia402_drive_node3.dcf
    -- canopen-guest.sh /hil/described.yaml --realtime --slack-ms 50 --sync-tolerance 0.5 --sync-outliers 0.25)
  set_tests_properties(hil.canopen_described PROPERTIES RUN_SERIAL TRUE)
endif()

# ----- RoSta's closed loop over CAN: two processes on vcan0 ----------------------------------
# tasc-simcart-static (the drives) and tasc-static run --hal (the kernel process: the sensors
# are simulated in it from the positions read over CAN, the cart pose is wheel odometry) at
# 50 Hz, the rate of rosta-vm.yaml that the emulated machine sustains (README.md). The watchdog
# deadline is 0.5 s there: a vCPU descheduled by a loaded host must not count as a hung bus.
if(TARGET tasc-simcart-static AND TARGET tasc-static)
  tasc_hil_test(rosta_over_can TIMEOUT 400 COMMAND bash ${hil_run} --timeout 300
    --bin $<TARGET_FILE:tasc-simcart-static> --bin $<TARGET_FILE:tasc-static>
    --bin ${CMAKE_CURRENT_SOURCE_DIR}/rosta-guest.sh
    --file ${CMAKE_CURRENT_SOURCE_DIR}/rosta-vm.yaml:/hil/rosta.yaml
    -- rosta-guest.sh /hil/rosta.yaml --rate 50 --log-rate 50 --seconds 8 --watchdog 0.5)
  set_tests_properties(hil.rosta_over_can PROPERTIES RUN_SERIAL TRUE)
else()
  message(STATUS "hil.rosta_over_can not registered: no tasc-simcart-static and tasc-static")
endif()

# ----- tasc doctor in the guest: vcan0 is there ------------------------------------------------
# The guest has CAN (vcan0 up) and no PREEMPT_RT: the CAN row passes, a missing interface
# fails, the kernel row warns, and the exit status is the worst verdict (fail: 2).
if(TARGET tasc-static)
  tasc_hil_test(doctor_in_guest COMMAND bash ${hil_match} zero
    "pass  can\\.vcan0 +'vcan0' is up, virtual CAN" "fail  can\\.nosuch0 +no interface 'nosuch0'"
    "warn  kernel\\.preempt_rt" "doctor rc 2" -- bash ${hil_run} --timeout 180
    --bin $<TARGET_FILE:tasc-static>
    -- sh -c "tasc-static doctor --can vcan0 --can nosuch0 --latency-seconds 0.5; echo \"doctor rc $?\"")
endif()

# ----- issue 11: every exit of `tasc run --hal` leaves the drives safe ---------------------------
# stop-guest.sh: three runs of tasc-static over vcan0 against tasc-simcart-static, which
# records the bus and checks it: an EMCY and a heartbeat loss during the start move, an
# EMCY in the real-time loop; each time quick stop to every drive within 70 ms (one 20 ms
# SYNC period + 50 ms of VM scheduling slack, as hil.canopen's --slack-ms), then disable
# voltage, then the NMT command, and no EMCY 0x8130 afterwards; the master heartbeat's
# median period within 3 % of 40 ms; the largest SYNC gap in the 2 s before the loop's first
# command (the handover from the start move) at most 150 ms (7.5 periods: room for a starved
# vCPU; before the fix the gap was 150-250 ms on an idle host, 0.8-1.5 s loaded). README.md.
if(TARGET tasc-simcart-static AND TARGET tasc-static)
  tasc_hil_test(canopen_fault_exit TIMEOUT 500 COMMAND bash ${hil_run} --timeout 400
    --bin $<TARGET_FILE:tasc-simcart-static> --bin $<TARGET_FILE:tasc-static>
    --bin ${CMAKE_CURRENT_SOURCE_DIR}/stop-guest.sh
    --file ${CMAKE_CURRENT_SOURCE_DIR}/rosta-vm.yaml:/hil/rosta.yaml
    -- stop-guest.sh /hil/rosta.yaml 70 150 --rate 50 --log-rate 50 --seconds 4 --watchdog 0.5)
  set_tests_properties(hil.canopen_fault_exit PROPERTIES RUN_SERIAL TRUE)
else()
  message(STATUS "hil.canopen_fault_exit not registered: no tasc-simcart-static and tasc-static")
endif()

# ----- issue 12: every measurement from outside the kernel process -----------------------------
# `tasc simcart` (the drives, the F/T sensor and the laser as CANopen nodes on vcan0, the
# vision process on DDS, the true world behind them) and `tasc run --hal` (the kernel) in the
# VM, `tasc` dynamically linked (--dyn-bin: its libraries, Cyclone DDS among them, copied in;
# DDS discovery by unicast on the guest's loopback, tasc's default network). external-guest.sh:
# RoSta converges; a fault per sensor kind gets its reaction within its deadline (50 ms of VM
# scheduling slack as hil.canopen_fault_exit's); the F/T loss during the start move stops it.
if(TARGET tasc)
  tasc_hil_test(rosta_external TIMEOUT 600 COMMAND bash ${hil_run} --timeout 500
    --dyn-bin $<TARGET_FILE:tasc> --bin ${CMAKE_CURRENT_SOURCE_DIR}/external-guest.sh
    --file ${CMAKE_CURRENT_SOURCE_DIR}/rosta-external-vm.yaml:/hil/rosta.yaml
    -- external-guest.sh /hil/rosta.yaml 50 --rate 50 --log-rate 50 --watchdog 0.5)
  set_tests_properties(hil.rosta_external PROPERTIES RUN_SERIAL TRUE)
endif()

# ----- issue 13: `tasc run --hal` stopped by SIGTERM -------------------------------------------
# signal-guest.sh: without --yes and no terminal the start move is refused (exit status 3);
# with --yes, SIGTERM 1 s into the loop (right after simcart's 'mark sigterm'): the commands
# ramp to zero within --stop-ramp 0.5 s (on the bus: never growing, at zero no sooner than
# 450 ms after the mark: one 20 ms period less, and the mark comes before the signal), then
# quick stop to every drive within 800 ms of the mark (the ramp + 300 ms of VM slack and the
# script's poll), disable voltage, the NMT command, no EMCY 0x8130; exit status 4.
if(TARGET tasc-simcart-static AND TARGET tasc-static)
  tasc_hil_test(stop_on_signal TIMEOUT 500 COMMAND bash ${hil_run} --timeout 400
    --bin $<TARGET_FILE:tasc-simcart-static> --bin $<TARGET_FILE:tasc-static>
    --bin ${CMAKE_CURRENT_SOURCE_DIR}/signal-guest.sh
    --file ${CMAKE_CURRENT_SOURCE_DIR}/rosta-vm.yaml:/hil/rosta.yaml
    -- signal-guest.sh /hil/rosta.yaml 0.5 450 800 --rate 50 --log-rate 50 --seconds 30 --watchdog 0.5)
  set_tests_properties(hil.stop_on_signal PROPERTIES RUN_SERIAL TRUE)
else()
  message(STATUS "hil.stop_on_signal not registered: no tasc-simcart-static and tasc-static")
endif()
