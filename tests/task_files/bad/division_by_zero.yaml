# Error: a constant parameter whose value divides by zero.
task: division_by_zero
parameters:
  gap: 0.1
  stiffness: 1 / (gap - 0.1)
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
