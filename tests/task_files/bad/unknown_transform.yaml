# Error: there is no transform element 'rot_w'.
task: unknown_transform
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
objects:
  plate:
    parent: world
    pose: [{trans: [0, 0, 0.1]}, {rot_w: 0.5}]
  tool: {parent: world, pose: {rpy: tool}}
joints:
  touch: {from: plate, to: tool, pose: {rpy: contact}}
loops:
  contact: [world, plate, touch, tool, world]
