template: laser_plane
description: >
  A laser range sensor whose beam is the z axis of a sensor frame, hitting a plane (the
  seed's feature d). f1 lies on the plane at the hit point with the plane frame's
  orientation, f2 on the beam at the hit point with the sensor frame's orientation.
  Feature coordinates: (x, y) of the hit point in the plane frame, the rpy angles of f2
  in f1, and z, the hit point's distance along the beam (eq. (6)); the sensor measures z
  (eq. (11)).
arguments:
  plane: ~      # frame whose xy-plane is the surface
  sensor: ~     # frame whose +z axis is the beam
  x_min: -1e9   # extent of the surface in the plane frame, m
  x_max: 1e9
  y_min: -1e9
  y_max: 1e9
  max_range: 2  # m
coordinates:
  feature:
    # The seed's Xf layout for feature d: x, y (19-20), rpy (21-23), z (24)
    ${as}: [x, y, yaw, pitch, roll, z]
objects:
  ${as}.on_plane:
    parent: "${plane}"
    pose: {trans: ["${as}.x", "${as}.y", 0]}
  ${as}.on_beam:
    parent: "${sensor}"
    pose: {trans: [0, 0, "${as}.z"]}
joints:
  ${as}.hit:
    from: "${as}.on_plane"
    to: "${as}.on_beam"
    pose: {rpy: {yaw: "${as}.yaw", pitch: "${as}.pitch", roll: "${as}.roll"}}
loops:
  ${as}: [world, "${as}.on_plane", "${as}.hit", "${as}.on_beam", world]
outputs:
  - name: "${as}.range"     # eq. (11)
    expr: "${as}.z"
    measured: true
    unit: m
    tolerance: 0.0005
    domain:   # the beam hits the surface in front of the sensor
      - {expr: "${as}.x", min: "${x_min}", max: "${x_max}"}
      - {expr: "${as}.y", min: "${y_min}", max: "${y_max}"}
      - {expr: "${as}.z", min: 0, max: "${max_range}"}
