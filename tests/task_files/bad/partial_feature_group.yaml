# Error: the loop uses only 5 of the 6 coordinates of its feature group.
task: partial_feature_group
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
objects:
  tool: {parent: world, pose: {rpy: tool}}
joints:
  touch:
    from: world
    to: tool
    pose: {rpy: {x: contact.x, y: contact.y, z: contact.z, roll: contact.roll, pitch: contact.pitch}}
loops:
  contact: [world, touch, tool, world]
