# A robot with one joint too few for RoSta (tasc run --hal must name the 'drives' line).
backend: sim
cart: {wheel_radius: 0.1, track: 0.5}
drives:
  - {name: joint1, kind: joint, node_id: 1}
  - {name: joint2, kind: joint, node_id: 2}
  - {name: joint3, kind: joint, node_id: 3}
  - {name: joint4, kind: joint, node_id: 4}
  - {name: joint5, kind: joint, node_id: 5}
  - {name: wheel_left, kind: wheel, node_id: 7}
  - {name: wheel_right, kind: wheel, node_id: 8}
