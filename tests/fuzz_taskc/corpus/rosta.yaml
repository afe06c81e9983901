# The RoSta reference task (Olsson 2007, after De Schutter et al., IJRR 2007):
# a Puma 560 on a differential-drive cart, a tripod pressure foot with a force/torque
# sensor, a camera on two drilled holes and a laser range sensor on the workpiece.
# 9 robot, 24 feature, 30 uncertainty coordinates, 4 loops, 11 outputs.
# Geometry and the coordinate layout: docs/rosta.md.
task: rosta
description: RoSta case study - Puma 560 on a differential-drive cart, tripod force/torque, camera on two holes, laser range

include:
  - puma560.yaml
  - diff_drive_cart.yaml
  - spring_contact.yaml
  - camera_point.yaml
  - laser_plane.yaml

layout:
  robot: [arm, cart]                          # Xq: 6 arm joints, then x_r, y_r, psi_r
  feature: [a, b, c, d]                       # Xf 1-6, 7-12, 13-18, 19-24
  uncertainty: [workpiece, tool, camera, arm.flange_error, mount]
  outputs: [a, b, c, d, cart]                 # the seed's h list

parameters:
  tool_length: {value: 0.3, unit: m}           # flange to tripod centre (TCP), along the approach axis
  camera_offset: {value: -0.1, unit: m}        # camera centre beside the TCP, along the flange x axis
  camera_height: {value: 0.25, unit: m}        # camera centre above the surface when aligned

coordinates:
  uncertainty:
    workpiece: [yaw, pitch, roll, x, y, z]    # chi_uI: modelled o1' -> true o1
    tool: [yaw, pitch, roll, x, y, z]         # chi_uIII^a: TCP calibration error
    camera: [yaw, pitch, roll, x, y, z]       # chi_uIII^bc: hand-eye calibration error
    mount: [yaw, pitch, roll, x, y, z]        # arm base on the cart (tasc's fifth group)

objects:
  workpiece:                                  # o1, nominally at (-1, 0, 1) in the world
    parent: world
    pose: [{trans: [-1, 0, 1]}, {inv: {rpy: workpiece}}]
    handles:
      f1a: {trans: [0.2, 0, 0]}                               # desired TCP alignment
      hole_b: [{trans: [0.1, -0.1, 0.001]}, {rot_x: pi}]      # z flipped to face the camera
      hole_c: [{trans: [0.1, 0.1, 0.001]}, {rot_x: pi}]
  tool:                                       # bolted to the flange (the seed's dummy joint5)
    parent: arm.flange
    handles:
      tcp: [{trans: [0, 0, tool_length]}, {rot_x: pi}, {inv: {rpy: tool}}]                       # f2a
      camera: [{trans: [camera_offset, 0, tool_length - camera_height]}, {inv: {rpy: camera}}]   # f2bc

use:
  - template: diff_drive_cart
    as: cart
    with: {wheel_radius: 0.1, track: 0.5, mount: [0.25, 0, 0.9]}
  - template: puma560
    as: arm
    with:
      parent: cart.top
      base_pose: {inv: {rpy: mount}}
  - {template: spring_contact, as: a, with: {surface: workpiece.f1a, tool: tool.tcp}}
  - {template: camera_point, as: b, with: {point: workpiece.hole_b, camera: tool.camera}}
  - {template: camera_point, as: c, with: {point: workpiece.hole_c, camera: tool.camera}}
  - template: laser_plane
    as: d
    with: {plane: workpiece, sensor: arm.flange, x_min: -0.1, x_max: 0.4, y_min: -0.25, y_max: 0.25}

# The aligned configuration (tool on f1a, all uncertainties zero); see docs/rosta.md.
# The cart stands 1.6 m behind the world origin facing +x (so x_r = 1.6, y_r = 0,
# psi_r = 0): the arm base is at (-1.35, 0, 0.9) in the world, 0.55 m from f1a.
nominal:
  cart.x_r: 1.6
  cart.y_r: 0
  cart.psi_r: 0
  arm.q1: 0.276321123148
  arm.q2: 1.34337975929
  arm.q3: -2.91506091463
  arm.q4: 3.14159265359
  arm.q5: 1.56991149824
  arm.q6: 0.276321123147

# The seed's aligned configuration has q4 = pi, outside the toolbox's conservative wrist
# limit [-110, 170] deg (puma560.yaml); the study drove the arm there, so this task widens
# q4 to the +-266 deg the toolbox gives the other wrist roll joint, q6 (docs/task-format.md).
range:
  arm.q4: [-266 * pi / 180, 266 * pi / 180]
