# hal/config/sim.yaml with the joints listed in another order: drives are bound to the
# task's coordinates by name, so the run is the same (ClosedLoopHardware.DrivesAreBoundByName).
backend: sim
cart: {wheel_radius: 0.1, track: 0.5}
drive_defaults: {encoder_counts: 4096, gear_ratio: 100, max_velocity: 1.0}
drives:
  - {name: wheel_right, wheel: right, node_id: 8, gear_ratio: 20, max_velocity: 5.0}
  - {name: joint4, coordinate: arm.q4, node_id: 4, gear_ratio: 50}
  - {name: joint1, coordinate: arm.q1, node_id: 1}
  - {name: joint6, coordinate: arm.q6, node_id: 6, gear_ratio: 50}
  - {name: wheel_left, wheel: left, node_id: 7, gear_ratio: 20, max_velocity: 5.0}
  - {name: joint3, coordinate: arm.q3, node_id: 3}
  - {name: joint2, coordinate: arm.q2, node_id: 2}
  - {name: joint5, coordinate: arm.q5, node_id: 5, gear_ratio: 50}
sensors:
  - {name: world, kind: sim}
measurements:
  d.range: {sensor: world, value: d.range}
  c.v: {sensor: world, value: c.v}
  c.u: {sensor: world, value: c.u}
  b.v: {sensor: world, value: b.v}
  b.u: {sensor: world, value: b.u}
  a.torque_y: {sensor: world, value: a.torque_y}
  a.torque_x: {sensor: world, value: a.torque_x}
  a.force_z: {sensor: world, value: a.force_z}
