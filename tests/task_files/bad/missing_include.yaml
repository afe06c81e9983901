# Error: the included template file does not exist.
task: missing_include
include:
  - ../../../tasks/templates/spring_contact.yaml
  - ../../../tasks/templates/no_such_template.yaml
coordinates:
  robot:
    tool: [x, y, z, roll, pitch, yaw]
