# Error: spring_contact has no argument 'tol' (a typo for 'tool').
task: unknown_template_argument
include:
  - ../../../tasks/templates/spring_contact.yaml
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
objects:
  plate: {parent: world}
  tool: {parent: world, pose: {rpy: tool}}
use:
  - template: spring_contact
    as: a
    with:
      surface: plate
      tol: tool
