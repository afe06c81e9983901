# Error: the template name is misspelt (spring_contact is the included one).
task: unknown_template
include:
  - ../../../tasks/templates/spring_contact.yaml
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
objects:
  plate: {parent: world}
  tool: {parent: world, pose: {rpy: tool}}
use:
  - template: spring_contct
    as: a
    with: {surface: plate, tool: tool}
