# Error: two finite translations whose product overflows.
task: pose_not_finite

parameters:
  k: {value: 100, tunable: true, unit: N/m, min: 0}
  plate_height: {value: 0.1, unit: m}

coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
  uncertainty:
    plate_error: [x, y, z, roll, pitch, yaw]

objects:
  plate:
    parent: world
    pose: [{trans: [1e308, 0, plate_height]}, {trans: [1e308, 0, 0]}, {inv: {rpy: plate_error}}]
  tool:
    parent: world
    pose: {rpy: tool}

joints:
  touch: {from: plate, to: tool, pose: {rpy: contact}}

loops:
  contact: [world, plate, touch, tool, world]

outputs:
  - {name: force, expr: k * contact.z}
