# Error: outputs are functions of chi_q and chi_f only, not of the uncertainty chi_u.
task: output_uses_uncertainty
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
  feature:
    contact: [x, y, z, roll, pitch, yaw]
  uncertainty:
    plate_error: [x, y, z, roll, pitch, yaw]
objects:
  plate: {parent: world, pose: {inv: {rpy: plate_error}}}
  tool: {parent: world, pose: {rpy: tool}}
joints:
  touch: {from: plate, to: tool, pose: {rpy: contact}}
loops:
  contact: [world, plate, touch, tool, world]
outputs:
  - {name: gap, expr: contact.z + plate_error.z}
