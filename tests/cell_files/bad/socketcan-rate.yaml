# The hardware's SYNC period (2 ms) is not the control period (1000 Hz).
task: rosta
rate: 1000
hal: ../../../hal/config/rosta-sensors.yaml
