# The built-in simulated robot (ideal velocity drives, unicycle cart) behind the same
# interface; the drives list gives the joint and wheel count. See docs/hal.md.
backend: sim
cart:
  wheel_radius: 0.1
  track: 0.5
drive_defaults:
  encoder_counts: 4096       # per motor revolution
  gear_ratio: 100            # motor revolutions per output revolution
  max_velocity: 1.0          # rad/s at the output
drives:
  - {name: joint1, kind: joint, node_id: 1}
  - {name: joint2, kind: joint, node_id: 2}
  - {name: joint3, kind: joint, node_id: 3}
  - {name: joint4, kind: joint, node_id: 4, gear_ratio: 50}
  - {name: joint5, kind: joint, node_id: 5, gear_ratio: 50}
  - {name: joint6, kind: joint, node_id: 6, gear_ratio: 50}
  - {name: wheel_left, kind: wheel, node_id: 7, gear_ratio: 20, max_velocity: 5.0}
  - {name: wheel_right, kind: wheel, node_id: 8, gear_ratio: 20, max_velocity: 5.0}
