template: diff_drive_cart
description: >
  A cart with two differentially driven wheels. Its robot coordinates (x_r, y_r, psi_r)
  are the pose of the world frame seen from the cart frame r (planar translation and
  z-rotation), which is what makes the seed's eq. (15) linear in the wheel speeds.
  The cart pose is measured directly (eq. (14)).
arguments:
  tolerance: 0.05      # how close to its reference the cart counts as arrived (m, rad)
  wheel_radius: 0.1     # R of eq. (15), m
  track: 0.5            # B of eq. (15), distance between the wheels, m
  mount: [0, 0, 0.5]    # position of the `top` handle (where an arm is bolted) in r
parameters:
  ${as}.wheel_radius: {value: "${wheel_radius}", tunable: true, unit: m, min: 0.01, max: 1}
  ${as}.track: {value: "${track}", tunable: true, unit: m, min: 0.05, max: 5}
coordinates:
  robot:
    ${as}: [x_r, y_r, psi_r]
range:   # a 200 m x 200 m hall around the world origin, ten turns either way
  ${as}.x_r: [-100, 100]
  ${as}.y_r: [-100, 100]
  ${as}.psi_r: [-20 * pi, 20 * pi]
objects:
  ${as}:
    parent: world
    # T_w_r = inv(T_r_w), T_r_w = Trans(x_r, y_r, 0) Rz(psi_r)
    pose: {inv: [{trans: ["${as}.x_r", "${as}.y_r", 0]}, {rot_z: "${as}.psi_r"}]}
    handles:
      top: {trans: "${mount}"}
outputs:   # eq. (14)
  - {name: "${as}.x_r", expr: "${as}.x_r", measured: true, unit: m, tolerance: "${tolerance}"}
  - {name: "${as}.y_r", expr: "${as}.y_r", measured: true, unit: m, tolerance: "${tolerance}"}
  - {name: "${as}.psi_r", expr: "${as}.psi_r", measured: true, unit: rad, tolerance: "${tolerance}"}
platform:
  differential_drive:
    x: "${as}.x_r"
    y: "${as}.y_r"
    psi: "${as}.psi_r"
    wheel_radius: "${as}.wheel_radius"
    track: "${as}.track"
