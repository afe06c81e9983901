backend: socketcan
canopen:
  interface: vcan0
  sync_period: 2
drives:
  - {node_id: 1, coordinate: arm.q1}
