# Error: the loop ends at 'tool' instead of returning to 'world'.
task: open_loop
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
  contact: [world, touch, tool]
