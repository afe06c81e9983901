# The built-in simulated cell: RoSta on the simulated cart, what `scripts/tasc run` does with
# its defaults, written out. `tasc run --config sim-cell.yaml`; any option given on the
# command line overrides this file (e.g. --fast --seconds 2). Every key: docs/cell-config.md.
task: rosta
seconds: 20             # simulated (and, paced, real) time of the run
rate: 1000              # Hz, the control rate
log_rate: 100           # Hz, rows of the time series
# no `hal:`: the built-in sim backend, every measurement from the simulated world
realtime:
  paced: true           # false: as fast as possible (--fast)
  priority: 0           # SCHED_FIFO priority of the cycle thread, 0: none
  mlock: true           # lock the process's memory (mlockall)
  watchdog: 0.05        # s: a HAL read or write longer than this stops the drives
  overrun: skip         # after an overrun: skip to the next period start (or: immediate)
  require: false        # true: refuse to start without SCHED_FIFO and the memory lock
gains: {}               # K_p per output name, 1/s (default 2), e.g. {a.force_z: 3}
teach: {a.z: -0.005}    # feature coordinates of the taught pose: the references
estimate: [default]     # estimated chi_u: the first group
limits:                 # the kernel's command limits (docs/cell-config.md)
  joint_velocity: 1.0   # rad/s; every command scaled together to keep within it
  joint_acceleration: 10  # rad/s^2
  wheel_velocity: 5.0   # rad/s of the cart's wheels
  wheel_acceleration: 20
  actuators: {}         # per actuator, e.g. {arm.q1: {velocity: 0.5}}
world:                  # the simulated world
  seed: 1
  disturbance: 0.005    # true chi_u = nominal + U(-d, d), m or rad
  noise: 0              # measurement noise, in output tolerances
dds:
  enabled: false        # true: publish rt/<namespace>/state, diagnostics (docs/dds.md)
  domain: 0
  namespace: tasc
  commands: false
logging:
  out: out/run          # run.csv and the plots
  plots: true
  progress: 1           # s between progress lines on stderr, 0: none
start:
  confirm: true         # ask before real drives move to the start pose (the simulation never asks)
stop:
  ramp_s: 0.5           # on SIGTERM/SIGINT: the commands ramped to zero within this time
  quick_stop: false
