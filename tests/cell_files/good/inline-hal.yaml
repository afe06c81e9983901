# A cell with its hardware inline: the simulated cart of hal/config/sim.yaml, at 500 Hz.
task: rosta
seconds: 0.5
rate: 500
log_rate: 50
realtime: {paced: false}
gains: {a.force_z: 3}
hal:
  backend: sim
  cart: {wheel_radius: 0.1, track: 0.5}
  drives:
    - {name: joint1, coordinate: arm.q1, node_id: 1}
    - {name: joint2, coordinate: arm.q2, node_id: 2}
    - {name: joint3, coordinate: arm.q3, node_id: 3}
    - {name: joint4, coordinate: arm.q4, node_id: 4}
    - {name: joint5, coordinate: arm.q5, node_id: 5}
    - {name: joint6, coordinate: arm.q6, node_id: 6}
    - {name: wheel_left, wheel: left, node_id: 7}
    - {name: wheel_right, wheel: right, node_id: 8}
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
logging: {out: out/inline-hal, plots: false}
