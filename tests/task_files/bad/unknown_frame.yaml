# Error: the loop names 'plat', which is no frame.
task: unknown_frame
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
objects:
  plate: {parent: world}
  tool: {parent: world, pose: {rpy: tool}}
joints:
  touch: {from: plate, to: tool, pose: {rpy: contact}}
loops:
  contact:
    - world
    - plat
    - touch
    - tool
    - world
