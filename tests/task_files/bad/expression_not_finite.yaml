# Error: an expression with a constant part that overflows to infinity.
task: expression_not_finite
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
objects:
  tool: {parent: world, pose: [{rpy: tool}, {trans: [0, 0, tool.x * 1e999]}]}
joints:
  touch: {from: world, to: tool, pose: {rpy: contact}}
loops:
  contact: [world, touch, tool, world]
