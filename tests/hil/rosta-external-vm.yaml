# tests/hil, hil.rosta_external: RoSta closed over CAN in the TCG-emulated VM at 50 Hz with
# every measurement from outside the kernel process: the drives and bus timing of rosta-vm.yaml,
# the force/torque sensor and the laser as CANopen sensor nodes and the camera features over DDS,
# all played by `tasc simcart` (the true world behind them). The sensors' ages fit the 20 ms SYNC
# and an emulated machine: a reading is at most a few periods old (hal/config/rosta-sensors.yaml
# is the same cell at 500 Hz).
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
sensors:
  - name: ft                    # tripod F/T sensor: TPDO1 on every SYNC
    kind: canopen
    node_id: 20
    heartbeat_consumer_ms: 250  # its heartbeat: canopen.heartbeat_producer_ms (50)
    on_loss: fault              # the tool's contact force: its loss stops the cell
    on_out_of_range: invalid
    values:
      - {name: fz, cob_id: 0x194, byte: 0, type: INTEGER16, scale: 0.01, min: -300, max: 300}   # N
      - {name: tx, cob_id: 0x194, byte: 2, type: INTEGER16, scale: 0.001, min: -30, max: 30}    # N m
      - {name: ty, cob_id: 0x194, byte: 4, type: INTEGER16, scale: 0.001, min: -30, max: 30}    # N m
  - name: laser                 # laser distance sensor, micrometres
    kind: canopen
    node_id: 21
    heartbeat_consumer_ms: 250
    on_loss: invalid            # its constraint drops out until it is back
    values:
      - {name: range, cob_id: 0x195, byte: 0, type: UNSIGNED32, scale: 1e-6, min: 0, max: 2, freeze_ms: 500}
  - name: camera                # image features of the vision process (30 Hz, 40 ms old)
    kind: dds
    topic: camera/features     # rt/<namespace>/camera/features
    values: [b_u, b_v, c_u, c_v]
measurements:
  a.force_z: {sensor: ft, value: fz, max_age_ms: 100}
  a.torque_x: {sensor: ft, value: tx, max_age_ms: 100}
  a.torque_y: {sensor: ft, value: ty, max_age_ms: 100}
  b.u: {sensor: camera, value: b_u, max_age_ms: 200}
  b.v: {sensor: camera, value: b_v, max_age_ms: 200}
  c.u: {sensor: camera, value: c_u, max_age_ms: 200}
  c.v: {sensor: camera, value: c_v, max_age_ms: 200}
  d.range: {sensor: laser, value: range, max_age_ms: 100}
