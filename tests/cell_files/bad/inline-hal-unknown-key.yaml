task: rosta
hal:
  backend: sim
  drives:
    - {name: joint1, coordinate: arm.q1, node_id: 1, speed: 2}
