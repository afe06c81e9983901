template: puma560
description: >
  Puma 560 arm, standard Denavit-Hartenberg parameters of the Robotics Toolbox for
  Matlab (P. Corke, mdl_puma560), the toolbox the RoSta study used. The base frame is
  the toolbox's (at the shoulder, z up); the flange handle is o2 with z along the
  approach direction. chi_uIV (the flange error) follows the seed: the true flange o2
  is the modelled one o2' times inv(T(chi_uIV)).
arguments:
  parent: ~       # frame the arm base is bolted to (world, a cart handle, ...)
  base_pose: []   # pose of the arm base in `parent` (a transform; identity by default)
coordinates:
  robot:
    ${as}: [q1, q2, q3, q4, q5, q6]
  uncertainty:
    ${as}.flange_error: [yaw, pitch, roll, x, y, z]
range:   # joint limits (rad) of the same toolbox model (mdl_puma560 qlim, from Wang & Chen, IEEE Trans. RA 7(4), 1991)
  ${as}.q1: [-160 * pi / 180, 160 * pi / 180]
  ${as}.q2: [-45 * pi / 180, 225 * pi / 180]
  ${as}.q3: [-225 * pi / 180, 45 * pi / 180]
  ${as}.q4: [-110 * pi / 180, 170 * pi / 180]
  ${as}.q5: [-100 * pi / 180, 100 * pi / 180]
  ${as}.q6: [-266 * pi / 180, 266 * pi / 180]
objects:
  ${as}:
    parent: ${parent}
    pose: ${base_pose}
    handles:
      flange:
        - dh:
            convention: standard
            links:
              - {theta: "${as}.q1", d: 0, a: 0, alpha: pi/2}
              - {theta: "${as}.q2", d: 0, a: 0.4318, alpha: 0}
              - {theta: "${as}.q3", d: 0.15005, a: 0.0203, alpha: -pi/2}
              - {theta: "${as}.q4", d: 0.4318, a: 0, alpha: pi/2}
              - {theta: "${as}.q5", d: 0, a: 0, alpha: -pi/2}
              - {theta: "${as}.q6", d: 0, a: 0, alpha: 0}
        - inv: {rpy: "${as}.flange_error"}
