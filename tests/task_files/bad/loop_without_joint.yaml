# Error: a path through the frame tree alone is always closed; a loop needs a joint.
task: loop_without_joint
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
objects:
  tool: {parent: world, pose: {rpy: tool}}
  probe: {parent: tool, pose: {rpy: contact}}
loops:
  contact: [world, probe, world]
