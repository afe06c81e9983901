# Error: the output expression has two operators in a row.
task: bad_expression
parameters:
  kz: {value: 2000, tunable: true}
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    a: [x, y, z, roll, pitch, yaw]
objects:
  tool: {parent: world, pose: {rpy: tool}}
joints:
  touch: {from: world, to: tool, pose: {rpy: a}}
loops:
  a: [world, touch, tool, world]
outputs:
  - name: a.force_z
    expr: "kz * * a.z"
