# tests/hil: the simulated cart over CANopen on vcan0 inside the TCG-emulated HIL VM with
# described drives (hil.canopen_described): canopen-vm.yaml's bus, joint1 in cyclic
# synchronous position mode with the test drive's EDS and an SDO init list, joint3 configured
# by its DCF (NodeID 3, ParameterValue 0x6083 / 0x6085), joint2 in torque mode; tasc-simcart
# plays them from the same files. The EDS/DCF paths are relative to this file (the guest
# has them at /hal/eds/, this file at /hil/).
backend: socketcan
canopen:
  interface: vcan0
  master_node_id: 127
  sync_period_ms: 10         # 100 Hz: what the TCG-emulated VM sustains (tests/hil/README.md)
  sync_cob_id: 0x80
  heartbeat_producer_ms: 50  # written to each drive's 0x1017
  heartbeat_consumer_ms: 250  # the master's timeout per drive
  master_heartbeat_ms: 50    # the master's own heartbeat ...
  drive_consumer_ms: 1000    # ... which each drive watches (0x1016:1); generous: a vCPU
                             # starved by a loaded host is not a dead master
  max_missed_tpdo: 10        # 100 ms: survives a starved vCPU on a loaded host
  sdo_timeout_ms: 200
  sdo_retries: 2
  enable_timeout_ms: 3000
cart:
  wheel_radius: 0.1
  track: 0.5
drive_defaults:
  encoder_counts: 4096       # per motor revolution
  gear_ratio: 100            # motor revolutions per output revolution
  max_velocity: 1.0          # rad/s at the output
drives:
  - name: joint1
    coordinate: arm.q1
    node_id: 1
    mode: position
    eds: ../hal/eds/cia402_drive.eds
    sdo:
      - {index: 0x6083, sub_index: 0, value: 20000}   # profile acceleration
  - {name: joint2, coordinate: arm.q2, node_id: 2, mode: torque, torque_gain: 2.0, rated_torque: 1.0,
     eds: ../hal/eds/cia402_drive.eds}
  - {name: joint3, coordinate: arm.q3, node_id: 3, dcf: ../hal/eds/cia402_drive_node3.dcf}
  - {name: joint4, coordinate: arm.q4, node_id: 4, gear_ratio: 50}
  - {name: joint5, coordinate: arm.q5, node_id: 5, gear_ratio: 50}
  - {name: joint6, coordinate: arm.q6, node_id: 6, gear_ratio: 50}
  - {name: wheel_left, wheel: left, node_id: 7, gear_ratio: 20, max_velocity: 5.0}
  - {name: wheel_right, wheel: right, node_id: 8, gear_ratio: 20, max_velocity: 5.0}
