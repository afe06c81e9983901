# /<ns>/state (DDS rt/<ns>/state): one sample per control cycle. Reliable, volatile, keep last 10
# (a default subscription and a sensor-data one both match). The vectors are laid out as
# Diagnostics names them (outputs, robot, estimated, measurements). docs/dds.md.

# mode
uint8 MODE_RUN=1   # the kernel's commands go to the drives
uint8 MODE_HOLD=2  # the kernel runs, the drives get zero velocity
uint8 MODE_STOP=3  # the drives get zero and the run ends

uint64 cycle          # cycles run, 0, 1, 2, ...
uint64 period         # schedule slot (> cycle + skipped periods after an overrun)
float64 t             # simulated time, s (= period / rate, the run's CSV column t)
int64 scheduled_ns    # CLOCK_MONOTONIC of the slot
int64 publish_ns      # CLOCK_MONOTONIC just before the write
uint8 mode            # MODE_*
uint32 kernel_faults  # raised in this cycle (tasc::KernelFault bits)
uint32 runner_faults  # latched runner faults (watchdog, read/write failed)
float64[] q           # chi_q
float64[] command     # commanded actuator velocities
float64[] y           # outputs z (measured) or model outputs
float64[] y_d         # references
bool[] valid          # per output: its measurement is valid
float64[] z           # per measurement: the value the kernel got, 0 when invalid
bool[] z_valid        # per measurement: valid (the sensor's verdict, within its binding's max age)
float64[] z_age       # per measurement: s, how old the reading is (0 when invalid)
uint32 stale          # valid measurements the kernel did not use in this cycle (too old)
float64[] f_hat       # chi_f estimate
float64[] u_hat       # the estimated chi_u subset (Diagnostics.estimated)
# timing of this cycle and of the run so far
int64 latency_ns      # wake-up latency
int64 compute_ns      # read + compute + write
bool overrun
uint64 overruns
uint64 missed_periods
uint64 ring_dropped   # records the logging thread never got
