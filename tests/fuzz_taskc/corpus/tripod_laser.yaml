# A second, smaller task assembled from the same templates, written only as this file:
# a fixed-base Puma 560 pressing a tripod foot onto a plate while a laser on the flange
# measures the distance to the plate. 6 robot, 12 feature, 18 uncertainty coordinates.
task: tripod_laser
description: Fixed-base Puma 560 with a tripod force/torque foot and a flange laser on a plate

include:
  - puma560.yaml
  - spring_contact.yaml
  - laser_plane.yaml

layout:
  uncertainty: [plate, foot, arm.flange_error]

coordinates:
  uncertainty:
    plate: [yaw, pitch, roll, x, y, z]
    foot: [yaw, pitch, roll, x, y, z]

objects:
  plate:
    parent: world
    pose: [{trans: [0.55, 0.1, -0.3]}, {inv: {rpy: plate}}]
    handles:
      target: {trans: [0.05, 0, 0]}
  foot:
    parent: arm.flange
    handles:
      tcp: [{trans: [0, 0, 0.15]}, {rot_x: pi}, {inv: {rpy: foot}}]

use:
  - {template: puma560, as: arm, with: {parent: world}}
  - {template: spring_contact, as: a, with: {surface: plate.target, tool: foot.tcp, kz: 5000}}
  - {template: laser_plane, as: d, with: {plane: plate, sensor: arm.flange}}

# The aligned configuration (foot on plate.target, all uncertainties zero).
nominal:
  arm.q1: 0.414402263255
  arm.q2: 0.541240652219
  arm.q3: -3.10353380695
  arm.q4: 0
  arm.q5: -0.579299498857
  arm.q6: -2.72719039034
