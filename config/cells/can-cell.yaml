# RoSta on CAN: the six joint drives and the cart's two wheels as CiA 402 drives over
# SocketCAN, the F/T sensor and the laser as CANopen sensor nodes, the camera over DDS
# (hal/config/rosta-sensors.yaml; tasc-simcart plays them on vcan0). Paced in real time at the
# bus's SYNC rate. `tasc config check can-cell.yaml` checks it without opening the bus;
# `tasc run --config can-cell.yaml` runs it. Every key: docs/cell-config.md.
task: rosta
seconds: 20
rate: 500               # Hz: the hardware file's SYNC period, 2 ms
log_rate: 100
hal: ../hal/rosta-sensors.yaml   # relative to this file
realtime:
  paced: true           # a bus runs on its own clock: always paced
  priority: 80          # SCHED_FIFO
  mlock: true
  watchdog: 0.01        # s: a bus read or write longer than this stops the drives
  overrun: skip
  require: true         # refuse to start degraded (no SCHED_FIFO, no memory lock)
gains: {}
teach: {a.z: -0.005}
estimate: [default]
limits:                 # the kernel's command limits (docs/cell-config.md)
  joint_velocity: 1.0   # rad/s; every command scaled together to keep within it
  joint_acceleration: 10  # rad/s^2
  wheel_velocity: 5.0   # rad/s of the cart's wheels
  wheel_acceleration: 20
  actuators: {}         # per actuator, e.g. {arm.q1: {velocity: 0.5}}
dds:
  enabled: true         # the state out; the camera's features come in on the same network
  domain: 0
  namespace: tasc
  commands: false       # true: references, gains, mode from rt/tasc/command
  diagnostics_period: 0.5
logging:
  out: out/can-cell
  plots: false
  progress: 1
start:
  confirm: true         # ask before the drives move to the start pose (`--yes`: do not)
stop:
  ramp_s: 0.5
  quick_stop: false
