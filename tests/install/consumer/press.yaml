# The consumer's own task: a free-floating 6-DoF tool pressing a spring contact onto a
# plate that is not quite where the model says. Force and two contact angles are measured.
task: press
description: Consumer task - a 6-DoF tool pressing onto a plate

parameters:
  k: {value: 100, tunable: true, unit: N/m, min: 1}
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
  - {name: force, expr: k * contact.z, measured: true, unit: N, tolerance: 0.01}
  - {name: roll, expr: contact.roll, measured: true, unit: rad, tolerance: 0.001}
  - {name: pitch, expr: contact.pitch, measured: true, unit: rad, tolerance: 0.001}

nominal:
  tool.z: plate_height
