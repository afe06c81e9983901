# Error: the stiffness handed to the template is no number; the error points here, at the
# argument, not into the template file.
task: template_argument_not_constant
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
      tool: tool
      kz: stiff
