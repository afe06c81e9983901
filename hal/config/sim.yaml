# The built-in simulated robot (ideal velocity drives, unicycle cart) behind the same
# interface; the drives list gives the joint and wheel count. See docs/hal.md.
backend: sim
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
# The sensors: the simulated world (the kernel process's, tasc::sim), one value per task
# measurement, named as the task names it. The cart pose (cart.x_r, cart.y_r, cart.psi_r)
# is bound to no sensor: it is the robot's own coordinates (wheel odometry), read from chi_q.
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
