# Error: the nominal configuration names a coordinate that does not exist.
task: nominal_not_a_coordinate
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
nominal:
  tool.z: 0.5
  tool.w: 0.1
