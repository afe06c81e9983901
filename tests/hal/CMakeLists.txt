# Hardware abstraction tests (issue: hal, CANopen, simcart). No socket anywhere: the
# CANopen tests use the in-memory bus; the HIL client runs its whole scenario in-process.
tasc_test(test_canopen_protocol tasc::hal)
tasc_test(test_cia402 tasc::hal)
tasc_test(test_hal_config tasc::hal)
tasc_test(test_canopen_master tasc::hal)
tasc_test(test_hal_backends tasc::hal)
tasc_test(test_frame_recorder tasc::hal)

set(hal_config ${PROJECT_SOURCE_DIR}/hal/config/socketcan.yaml)
# The static HIL client (what the VM runs) against in-process drives: every check passes.
tasc_cli_test(hal_hil_in_memory zero
  MATCH "PASS sdo configuration" "PASS sync period" "PASS controlword sequence wheel_right"
        "PASS bus off: reaction" "PASS tpdo delay node 5: enabled again after reset" "PASS tasc-canopen-hil: 0 failed"
  COMMAND $<TARGET_FILE:tasc-canopen-hil-static> --config ${hal_config} --in-memory --seconds 1)
tasc_cli_test(hal_simcart_bad_config nonzero
  MATCH "unknown_field\\.yaml:4:3: error: field 'canopen\\.sync_period'"
  COMMAND $<TARGET_FILE:tasc-simcart-static> --config ${CMAKE_CURRENT_SOURCE_DIR}/configs/unknown_field.yaml)
# Without CAN (this host) the real-bus modes fail loudly, never pass silently.
tasc_cli_test(hal_hil_needs_can nonzero MATCH "FAIL tasc-canopen-hil: socketcan"
  COMMAND $<TARGET_FILE:tasc-canopen-hil> --config ${hal_config} --interface tascnone0)
tasc_cli_test(hal_simcart_needs_can nonzero MATCH "tasc-simcart: socketcan"
  COMMAND $<TARGET_FILE:tasc-simcart> --config ${hal_config} --interface tascnone0 --no-control)
add_test(NAME hal.static_binaries_are_static
  COMMAND bash -c "for b in \"$0\" \"$1\"; do readelf -lW \"$b\" | grep -q 'Requesting program interpreter' && { echo \"dynamically linked: $b\"; exit 1; }; readelf -dW \"$b\" | grep -q NEEDED && { echo \"needs shared libraries: $b\"; exit 1; }; done; echo static"
          $<TARGET_FILE:tasc-simcart-static> $<TARGET_FILE:tasc-canopen-hil-static>)

add_subdirectory(fuzz)
