# Error: 'handels' is a typo for 'handles'.
task: unknown_field
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
objects:
  plate:
    parent: world
    handels:
      target: {trans: [0.1, 0, 0]}
  tool: {parent: world, pose: {rpy: tool}}
joints:
  touch: {from: plate, to: tool, pose: {rpy: contact}}
loops:
  contact: [world, plate, touch, tool, world]
