# Error: a stray closing bracket after the loop's flow sequence.
task: yaml_syntax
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
  contact: [world, touch, tool, world]]
outputs:
  - {name: force, expr: 100 * contact.z}
