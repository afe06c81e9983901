template: camera_point
description: >
  A point feature seen by a calibrated camera (the seed's features b and c, a drilled
  hole). The feature coordinates are the rpy/translation of the pose of the point frame
  f1 in the camera frame f2 (centre of projection, z forward), eqs. (2)-(3); the camera
  measures its normalised image coordinates x/z, y/z (eqs. (9)-(10)), scaled by `focal`.
arguments:
  point: ~      # f1: frame at the point, oriented like the camera when aligned
  camera: ~     # f2: camera frame
  focal: 1      # image scale (1: normalised image coordinates)
  fov: 0.6      # half width of the image in normalised coordinates (tan of the half angle)
  near: 0.02    # closest visible distance, m
parameters:
  ${as}.focal: {value: "${focal}", tunable: true, min: 0.01, max: 10000}   # normalised (1) up to pixels
coordinates:
  feature:
    ${as}: [yaw, pitch, roll, x, y, z]
joints:
  # pose of the camera in f1 = inv(pose of f1 in the camera)
  ${as}.sight: {from: "${point}", to: "${camera}", pose: {inv: {rpy: "${as}"}}}
loops:
  ${as}: [world, "${point}", "${as}.sight", "${camera}", world]
# The point is seen while it is in front of the camera and inside the image.
outputs:
  - name: "${as}.u"
    expr: "${as}.focal * ${as}.x / ${as}.z"
    measured: true
    tolerance: 0.001
    domain: &in_view
      - {expr: "${as}.z", min: "${near}"}
      - {expr: "${as}.x / ${as}.z", min: "-${fov}", max: "${fov}"}
      - {expr: "${as}.y / ${as}.z", min: "-${fov}", max: "${fov}"}
  - name: "${as}.v"
    expr: "${as}.focal * ${as}.y / ${as}.z"
    measured: true
    tolerance: 0.001
    domain: *in_view
