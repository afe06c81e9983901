# RoSta's drives, but a cart whose track is not the one the task models.
backend: sim
cart:
  wheel_radius: 0.1
  track: 0.6
drives:
  - {name: joint1, coordinate: arm.q1, node_id: 1}
  - {name: joint2, coordinate: arm.q2, node_id: 2}
  - {name: joint3, coordinate: arm.q3, node_id: 3}
  - {name: joint4, coordinate: arm.q4, node_id: 4}
  - {name: joint5, coordinate: arm.q5, node_id: 5}
  - {name: joint6, coordinate: arm.q6, node_id: 6}
  - {name: wheel_left, wheel: left, node_id: 7}
  - {name: wheel_right, wheel: right, node_id: 8}
