# The simulated cart over CANopen: 6 joint drives and 2 wheel drives on vcan0, the
# configuration tasc-simcart and tasc-canopen-hil share. See docs/hal.md.
backend: socketcan
canopen:
  interface: vcan0
  master_node_id: 127
  sync_period_ms: 2          # the control rate: 500 Hz
  sync_cob_id: 0x80
  heartbeat_producer_ms: 20  # written to each drive's 0x1017
  heartbeat_consumer_ms: 60  # the master's timeout per drive
  master_heartbeat_ms: 20    # the master's own heartbeat ...
  drive_consumer_ms: 100     # ... which each drive watches (0x1016:1)
  max_missed_tpdo: 3
  sdo_timeout_ms: 50
  sdo_retries: 2
  enable_timeout_ms: 1000
cart:
  wheel_radius: 0.1
  track: 0.5
drive_defaults:
  encoder_counts: 4096       # per motor revolution
  gear_ratio: 100            # motor revolutions per output revolution
  max_velocity: 1.0          # rad/s at the output
drives:
  - {name: joint1, coordinate: arm.q1, node_id: 1}
  - {name: joint2, coordinate: arm.q2, node_id: 2}
  - {name: joint3, coordinate: arm.q3, node_id: 3}
  - {name: joint4, coordinate: arm.q4, node_id: 4, gear_ratio: 50}
  - {name: joint5, coordinate: arm.q5, node_id: 5, gear_ratio: 50}
  - {name: joint6, coordinate: arm.q6, node_id: 6, gear_ratio: 50}
  - {name: wheel_left, wheel: left, node_id: 7, gear_ratio: 20, max_velocity: 5.0}
  - {name: wheel_right, wheel: right, node_id: 8, gear_ratio: 20, max_velocity: 5.0}
