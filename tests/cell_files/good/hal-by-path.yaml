# The simulated cart's hardware file by path (relative to this file), a short fast run.
task: rosta
seconds: 0.5
rate: 200
log_rate: 20
hal: ../../../hal/config/sim.yaml
realtime: {paced: false}
