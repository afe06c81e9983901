# Error: 'rpy' needs a group of 6 coordinates; this robot group has 5.
task: rpy_group_size
coordinates:
  robot:
    tool: [x, y, z, roll, pitch]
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
