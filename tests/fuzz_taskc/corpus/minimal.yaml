# The smallest useful task: a free-floating 6-DoF tool pressing a spring contact onto a
# plate. Used by test_task_errors (load_task + generate) and compiled by the test build.
task: minimal
description: Free-floating 6-DoF tool on a spring contact with a plate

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
    pose: [{trans: [0, 0, plate_height]}, {inv: {rpy: plate_error}}]
  tool:
    parent: world
    pose: {rpy: tool}

joints:
  touch: {from: plate, to: tool, pose: {rpy: contact}}

loops:
  contact: [world, plate, touch, tool, world]

outputs:
  - {name: force, expr: k * contact.z, measured: true, unit: N}
  - {name: tilt, expr: "atan2(contact.roll, 1) + contact.pitch^2 / 2", measured: false}

nominal:
  tool.z: plate_height
