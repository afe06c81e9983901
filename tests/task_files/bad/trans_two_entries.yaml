# Error: 'trans' takes x, y and z; this one has two entries.
task: trans_two_entries
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
objects:
  plate:
    parent: world
    pose: {trans: [0, 0.1]}
  tool: {parent: world, pose: {rpy: tool}}
joints:
  touch: {from: plate, to: tool, pose: {rpy: contact}}
loops:
  contact: [world, plate, touch, tool, world]
