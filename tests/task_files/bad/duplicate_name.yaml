# Error: the joint is named like an object; frames and joints share one namespace.
task: duplicate_name
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
objects:
  plate: {parent: world}
  tool: {parent: world, pose: {rpy: tool}}
joints:
  plate: {from: plate, to: tool, pose: {rpy: contact}}
loops:
  contact: [world, plate, plate, tool, world]
