# An SDO init list asks for a write the drive's EDS forbids (0x6083 above its HighLimit):
# a start-up error naming the node, the object and the EDS line (hal.simcart_eds_forbids).
backend: socketcan
canopen: {interface: vcan0}
drives:
  - name: joint3
    coordinate: arm.q3
    node_id: 3
    eds: ../eds/cia402_drive.eds
    sdo:
      - {index: 0x6083, sub_index: 0, value: 200000}
