# Error: sinh is not one of the functions of task expressions.
task: unknown_function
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
outputs:
  - name: stretch
    expr: 2 * sinh(contact.z)
