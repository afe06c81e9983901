# Hardware abstraction tests (issue: hal, CANopen, simcart). No socket anywhere: the
# CANopen tests use the in-memory bus; the HIL client runs its whole scenario in-process.
tasc_test(test_canopen_protocol tasc::hal)
tasc_test(test_cia402 tasc::hal)
tasc_test(test_hal_config tasc::hal)
tasc_test(test_eds tasc::hal)
tasc_test(test_drive_description tasc::hal_simulated)
tasc_test(test_canopen_master tasc::hal_simulated)
tasc_test(test_hal_backends tasc::hal_simulated)
tasc_test(test_frame_recorder tasc::hal_simulated)
tasc_test(test_odometry_and_stop tasc::hal_simulated)
tasc_test(test_measurements tasc::hal)
tasc_test(test_sensor_node tasc::hal_simulated)
tasc_test(test_closed_loop_hardware tasc::loop tasc::task::rosta)

set(hal_config ${PROJECT_SOURCE_DIR}/hal/config/socketcan.yaml)
# The static HIL client (what the VM runs) against in-process drives: every check passes.
tasc_cli_test(hal_hil_in_memory zero
  MATCH "PASS sdo configuration" "PASS sync period" "PASS controlword sequence wheel_right"
        "PASS bus off: reaction" "PASS tpdo delay node 5: enabled again after reset" "PASS tasc-canopen-hil: 0 failed"
  COMMAND $<TARGET_FILE:tasc-canopen-hil-static> --config ${hal_config} --in-memory --seconds 1)
# The same with the RoSta sensor nodes on the bus (their frames and heartbeats beside the drives').
tasc_cli_test(hal_hil_in_memory_with_sensor_nodes zero MATCH "PASS tasc-canopen-hil: 0 failed"
  COMMAND $<TARGET_FILE:tasc-canopen-hil-static> --config ${PROJECT_SOURCE_DIR}/hal/config/rosta-sensors.yaml
          --in-memory --seconds 1)
# issue 16: drives described by EDS / DCF files (tests/hal/eds): joint1 in position mode with an
# SDO init list, joint2 in torque mode, joint3 configured by its DCF; the simulated drives load
# the same files. Every check of the HIL client passes.
tasc_cli_test(hal_hil_in_memory_described zero
  MATCH "PASS sdo configuration: 25 expedited writes" "PASS cyclic motion over the bus" "PASS tasc-canopen-hil: 0 failed"
  COMMAND $<TARGET_FILE:tasc-canopen-hil-static> --config ${PROJECT_SOURCE_DIR}/tests/hil/described-vm.yaml --in-memory --seconds 1)
# An SDO write the EDS forbids: a start-up error naming the node, the object and the EDS line,
# before anything is sent (the master side and simcart read the same configuration).
tasc_cli_test(hal_simcart_eds_forbids nonzero
  MATCH "eds_forbids_write\\.yaml:11:1: error: field 'drives\\[0\\]\\.sdo\\[0\\]': node 3 \\(drive 'joint3'\\): SDO write 0x6083:00 = 200000 refused by its EDS: [^ ]*cia402_drive\\.eds:527: object 0x6083:00 'Profile acceleration': 200000 is above HighLimit 100000"
  COMMAND $<TARGET_FILE:tasc-simcart-static> --config ${CMAKE_CURRENT_SOURCE_DIR}/configs/eds_forbids_write.yaml)
tasc_cli_test(hal_hil_eds_forbids nonzero
  MATCH "FAIL tasc-canopen-hil: [^ ]*eds_forbids_write\\.yaml:11:1: error: field 'drives\\[0\\]\\.sdo\\[0\\]': node 3 \\(drive 'joint3'\\): SDO write 0x6083:00"
  COMMAND $<TARGET_FILE:tasc-canopen-hil-static> --config ${CMAKE_CURRENT_SOURCE_DIR}/configs/eds_forbids_write.yaml --in-memory)
tasc_cli_test(hal_simcart_bad_config nonzero
  MATCH "unknown_field\\.yaml:4:3: error: field 'canopen\\.sync_period'"
  COMMAND $<TARGET_FILE:tasc-simcart-static> --config ${CMAKE_CURRENT_SOURCE_DIR}/configs/unknown_field.yaml)
# Without CAN (this host) the real-bus modes fail loudly, never pass silently.
tasc_cli_test(hal_hil_needs_can nonzero MATCH "FAIL tasc-canopen-hil: socketcan"
  COMMAND $<TARGET_FILE:tasc-canopen-hil> --config ${hal_config} --interface tascnone0)
tasc_cli_test(hal_simcart_needs_can nonzero MATCH "tasc-simcart: socketcan"
  COMMAND $<TARGET_FILE:tasc-simcart> --config ${hal_config} --interface tascnone0 --no-control)
# tasc run --hal: the closed loop on the hardware a configuration names; a configuration
# that does not fit the task is an error naming file:line:field.
set(run_configs ${CMAKE_CURRENT_SOURCE_DIR}/configs)
tasc_cli_test(run_hal_sim_file zero MATCH "\"converged\": true" "\"hardware\": {\"backend\": \"sim\", \"config\": \"[^\"]*sim\\.yaml\""
  COMMAND $<TARGET_FILE:tasc> run --hal ${PROJECT_SOURCE_DIR}/hal/config/sim.yaml --fast --seconds 6 --json --no-plots
          --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_sim)
tasc_cli_test(run_hal_wrong_drives nonzero
  MATCH "five_joints\\.yaml:4:1: error: field 'drives': 5 joint drives and 2 wheel drives, the task 'rosta' needs 6 joint drives and 2"
  COMMAND $<TARGET_FILE:tasc> run --hal ${run_configs}/five_joints.yaml --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
tasc_cli_test(run_hal_wrong_geometry nonzero
  MATCH "wrong_track\\.yaml:5:1: error: field 'cart\\.track': 0\\.6 m, but the task 'rosta' models 0\\.5 m"
  COMMAND $<TARGET_FILE:tasc> run --hal ${run_configs}/wrong_track.yaml --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
# issue 12: drives and measurements are bound by name; each kind of binding error names
# file:line and the field.
tasc_cli_test(run_hal_unknown_coordinate nonzero
  MATCH "unknown_coordinate\\.yaml:7:1: error: field 'drives\\[2\\]\\.coordinate': 'arm\\.q9' is not a joint coordinate of the task 'rosta' \\(joints: arm\\.q1, "
  COMMAND $<TARGET_FILE:tasc> run --hal ${run_configs}/unknown_coordinate.yaml --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
tasc_cli_test(run_hal_unbound_measurement nonzero
  MATCH "unbound_measurement\\.yaml:[0-9]+:1: error: field 'measurements': the task's measurement 'd\\.range' is not bound to a sensor value"
  COMMAND $<TARGET_FILE:tasc> run --hal ${run_configs}/unbound_measurement.yaml --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
tasc_cli_test(run_hal_unknown_measurement nonzero
  MATCH "unknown_measurement\\.yaml:16:1: error: field 'measurements\\.a\\.force_w': 'a\\.force_w' is not a measurement of the task 'rosta' \\(measurements: a\\.force_z, "
  COMMAND $<TARGET_FILE:tasc> run --hal ${run_configs}/unknown_measurement.yaml --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
tasc_cli_test(run_hal_unknown_sensor nonzero
  MATCH "unknown_sensor\\.yaml:18:24: error: field 'measurements\\.a\\.torque_y\\.sensor': unknown sensor 'ft' \\(known: world\\)"
  COMMAND $<TARGET_FILE:tasc> run --hal ${run_configs}/unknown_sensor.yaml --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
tasc_cli_test(run_hal_dds_on_sim nonzero
  MATCH "dds_on_sim\\.yaml:15:1: error: field 'sensors\\[1\\]': sensor 'camera' \\(kind dds\\) stamps on CLOCK_MONOTONIC"
  COMMAND $<TARGET_FILE:tasc> run --hal ${run_configs}/dds_on_sim.yaml --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
tasc_cli_test(run_hal_two_worlds nonzero
  MATCH "two_worlds\\.yaml:15:1: error: field 'sensors\\[1\\]': a second simulated world \\(kind sim\\) 'world2'"
  COMMAND $<TARGET_FILE:tasc> run --hal ${run_configs}/two_worlds.yaml --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
tasc_cli_test(run_hal_parse_error nonzero MATCH "unknown_field\\.yaml:4:3: error: field 'canopen\\.sync_period'"
  COMMAND $<TARGET_FILE:tasc> run --hal ${run_configs}/unknown_field.yaml --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
tasc_cli_test(run_hal_rate_mismatch nonzero
  MATCH "socketcan\\.yaml:7:1: error: field 'canopen\\.sync_period_ms': 2 ms \\(500 Hz\\) is the control period, but the run's rate is 1000 Hz"
  COMMAND $<TARGET_FILE:tasc> run --hal ${hal_config} --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
tasc_cli_test(run_hal_socketcan_fast nonzero MATCH "socketcan\\.yaml:3:1: error: field 'backend': socketcan runs on the bus's clock"
  COMMAND $<TARGET_FILE:tasc> run --hal ${hal_config} --rate 500 --fast --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)
# This host has no CAN: the real bus fails loudly.
# (rosta-vm.yaml: the HIL's RoSta cell on vcan0 with its sensors bound: socketcan.yaml is the
# bus example and binds no sensors, which the run would refuse before it opens the bus.)
tasc_cli_test(run_hal_needs_can nonzero MATCH "tasc: error: .*(CAN|vcan0)"
  COMMAND $<TARGET_FILE:tasc> run --hal ${PROJECT_SOURCE_DIR}/tests/hil/rosta-vm.yaml --rate 50 --log-rate 50 --seconds 1 --no-plots --out ${CMAKE_CURRENT_BINARY_DIR}/run_hal_bad)

add_test(NAME hal.static_binaries_are_static
  COMMAND bash -c "for b in \"$0\" \"$1\"; do readelf -lW \"$b\" | grep -q 'Requesting program interpreter' && { echo \"dynamically linked: $b\"; exit 1; }; readelf -dW \"$b\" | grep -q NEEDED && { echo \"needs shared libraries: $b\"; exit 1; }; done; echo static"
          $<TARGET_FILE:tasc-simcart-static> $<TARGET_FILE:tasc-canopen-hil-static>)
if(TARGET tasc-static)
  add_test(NAME hal.tasc_static_is_static
    COMMAND bash -c "readelf -lW \"$0\" | grep -q 'Requesting program interpreter' && exit 1; readelf -dW \"$0\" | grep -q NEEDED && exit 1; \"$0\" task list"
            $<TARGET_FILE:tasc-static>)
  set_tests_properties(hal.tasc_static_is_static PROPERTIES PASS_REGULAR_EXPRESSION "rosta")
endif()

# The production library carries no simulation: no simulated drive or sensor node, no frame
# recorder (they are in tasc::hal_simulated).
add_test(NAME hal.production_has_no_simulation
  COMMAND bash -c "nm -C \"$0\" | grep -E 'SimulatedDrive|SimulatedSensorNode|FrameRecorder' && { echo \"simulation in $0\"; exit 1; }; nm -C \"$1\" | grep -q 'SimulatedSensorNode::on_sync' || { echo \"nm found nothing in $1\"; exit 1; }; echo clean"
          $<TARGET_FILE:tasc_hal> $<TARGET_FILE:tasc_hal_simulated>)
set_tests_properties(hal.production_has_no_simulation PROPERTIES PASS_REGULAR_EXPRESSION "^clean")

add_subdirectory(fuzz)
