# Error: the output names a coordinate that does not exist (contact.w).
task: unknown_coordinate
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
objects:
  tool: {parent: world, pose: {rpy: tool}}
joints:
  touch: {from: world, to: tool, pose: {rpy: contact}}
loops:
  contact: [world, touch, tool, world]
outputs:
  - {name: force, expr: 100 * contact.w}
