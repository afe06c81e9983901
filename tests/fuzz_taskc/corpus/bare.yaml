# The same contact as minimal.yaml with nothing optional: no uncertainty coordinates, no
# tunable parameters and no measurements (the compiler's empty-section paths).
task: bare
description: Free-floating tool on a spring contact, no uncertainties, parameters or measurements

parameters:
  k: 100

coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]

objects:
  tool:
    parent: world
    pose: {rpy: tool}

joints:
  touch: {from: world, to: tool, pose: {rpy: contact}}

loops:
  contact: [world, touch, tool, world]

outputs:
  - {name: force, expr: k * contact.z}
