# Error: a tunable parameter whose range is empty.
task: parameter_range_empty

parameters:
  k: {value: 100, tunable: true, unit: N/m, min: 200, max: 100}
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
  - {name: force, expr: k * contact.z}
