# Error: the spring_contact template needs the argument 'tool'.
task: missing_argument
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
    with: {surface: plate}
