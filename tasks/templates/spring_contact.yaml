template: spring_contact
description: >
  A compliant contact with all six degrees of freedom between a surface frame f1 and a
  tool frame f2 (the seed's feature a, the tripod pressure foot). The feature
  coordinates are the rpy/translation of the pose of f2 in f1 (eq. (1)); the
  force/torque sensor sees linear springs on them (eqs. (7)-(8)), measured in f2.
arguments:
  surface: ~    # f1: frame on the workpiece at the desired alignment of the tool centre point
  tool: ~       # f2: frame on the tool at its centre point, oriented like f1 when aligned
  kz: 2000      # axial stiffness, N/m
  kphi: 20      # roll (x) stiffness, N m/rad
  ktheta: 20    # pitch (y) stiffness, N m/rad
  reach: 0.05   # spring travel, m: the foot touches while -reach <= z <= 0
parameters:
  ${as}.kz: {value: "${kz}", tunable: true, unit: N/m, min: 0, max: 1e7}
  ${as}.kphi: {value: "${kphi}", tunable: true, unit: N m/rad, min: 0, max: 1e5}
  ${as}.ktheta: {value: "${ktheta}", tunable: true, unit: N m/rad, min: 0, max: 1e5}
coordinates:
  feature:
    # The seed's Xf layout: rpy2Rt(yaw, pitch, roll, x, y, z)
    ${as}: [yaw, pitch, roll, x, y, z]
joints:
  ${as}.contact: {from: "${surface}", to: "${tool}", pose: {rpy: "${as}"}}
loops:
  ${as}: [world, "${surface}", "${as}.contact", "${tool}", world]
# The spring model holds while the foot touches the surface (z <= 0): in free space the
# sensor reads zero force and is "not valid" for the task.
outputs:
  - {name: "${as}.force_z", expr: "${as}.kz * ${as}.z", measured: true, unit: N, tolerance: 0.2,   # eq. (7)
     domain: [{expr: "${as}.z", min: "-${reach}", max: 0}]}
  - {name: "${as}.torque_x", expr: "${as}.kphi * ${as}.roll", measured: true, unit: N m, tolerance: 0.01,   # eq. (8)
     domain: [{expr: "${as}.z", min: "-${reach}", max: 0}]}
  - {name: "${as}.torque_y", expr: "${as}.ktheta * ${as}.pitch", measured: true, unit: N m, tolerance: 0.01,   # eq. (8)
     domain: [{expr: "${as}.z", min: "-${reach}", max: 0}]}
