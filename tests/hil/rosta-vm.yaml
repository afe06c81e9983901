# tests/hil, hil.rosta_over_can: RoSta closed over CAN in the TCG-emulated VM at 50 Hz. Like
# canopen-vm.yaml, with a 20 ms SYNC: the kernel step takes a median 7.6 ms in the emulated
# machine (loaded host), so 100 Hz overran in half the periods (tests/hil/README.md).
backend: socketcan
canopen:
  interface: vcan0
  master_node_id: 127
  sync_period_ms: 20         # 50 Hz: the RoSta cycle the emulated machine sustains
  sync_cob_id: 0x80
  heartbeat_producer_ms: 50  # written to each drive's 0x1017
  heartbeat_consumer_ms: 250  # the master's timeout per drive
  master_heartbeat_ms: 40    # the master's own heartbeat, a multiple of the SYNC period ...
  drive_consumer_ms: 1000    # ... which each drive watches (0x1016:1); generous: a vCPU
                             # starved by a loaded host is not a dead master
  max_missed_tpdo: 10        # 200 ms: survives a starved vCPU on a loaded host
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
  - {name: joint1, coordinate: arm.q1, node_id: 1}
  - {name: joint2, coordinate: arm.q2, node_id: 2}
  - {name: joint3, coordinate: arm.q3, node_id: 3}
  - {name: joint4, coordinate: arm.q4, node_id: 4, gear_ratio: 50}
  - {name: joint5, coordinate: arm.q5, node_id: 5, gear_ratio: 50}
  - {name: joint6, coordinate: arm.q6, node_id: 6, gear_ratio: 50}
  - {name: wheel_left, wheel: left, node_id: 7, gear_ratio: 20, max_velocity: 5.0}
  - {name: wheel_right, wheel: right, node_id: 8, gear_ratio: 20, max_velocity: 5.0}
# The sensors: the simulated world in the kernel process, computed from the positions read
# over CAN (the cart pose is wheel odometry, read from chi_q).
sensors:
  - {name: world, kind: sim}
measurements:
  a.force_z: {sensor: world, value: a.force_z}
  a.torque_x: {sensor: world, value: a.torque_x}
  a.torque_y: {sensor: world, value: a.torque_y}
  b.u: {sensor: world, value: b.u}
  b.v: {sensor: world, value: b.v}
  c.u: {sensor: world, value: c.u}
  c.v: {sensor: world, value: c.v}
  d.range: {sensor: world, value: d.range}
