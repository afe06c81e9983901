# The cart's arm in the layout of ros2_canopen's bus.yml (docs/hal.md "ros2_canopen's bus.yml
# side by side"): master, defaults, nodes by name, a DCF per node, sync period in us.
backend: socketcan
master:
  node_id: 127
  sync_period: 10000          # us, as bus.yml
  heartbeat_producer: 50      # ms: the master's own heartbeat
  interface: vcan0
  heartbeat_producer_ms: 50   # each node's 0x1017 (bus.yml: defaults.heartbeat_producer)
  heartbeat_consumer_ms: 250
  drive_consumer_ms: 1000
defaults:
  eds: ../eds/cia402_drive.eds
  gear_ratio: 100
  sdo:
    - {index: 0x6083, sub_index: 0, value: 20000}    # profile acceleration
nodes:
  joint1: {node_id: 1, coordinate: arm.q1, mode: position}
  joint2: {node_id: 2, coordinate: arm.q2}
  joint3:
    node_id: 3
    coordinate: arm.q3
    dcf: ../eds/cia402_drive_node3.dcf
    sdo: []
    tpdo:
      1: {enabled: true, cob_id: auto, transmission: 0x01,
          mapping: [{index: 0x6041, sub_index: 0}, {index: 0x6064, sub_index: 0}]}
      2: {enabled: true, cob_id: auto, transmission: 0x01,
          mapping: [{index: 0x606C, sub_index: 0}, {index: 0x6061, sub_index: 0}]}
