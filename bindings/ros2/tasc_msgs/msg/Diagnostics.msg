# /<ns>/diagnostics (DDS rt/<ns>/diagnostics): every 0.5 s and on every change. Reliable, transient
# local, keep last 1: a subscription with transient local durability that joins late gets the
# current picture at once. docs/dds.md.
string task
string version              # of the publishing process: "tasc 0.1.0 (git 0123456789ab)"
uint64 cycle
float64 rate                # control rate, Hz
uint8 mode                  # State.MODE_*
bool commands_enabled       # /<ns>/command is read
uint32 kernel_faults        # all kernel faults so far
uint32 runner_faults
Fault[] faults
uint64 overruns
uint64 missed_periods
uint64 ring_dropped
uint64 dds_dropped          # states the publisher thread never got
int64 latency_max_ns
int64 compute_max_ns
DriveState[] drives
# layout of State and the current settings ("latest settings")
string[] outputs
string[] units
float64[] tolerances
string[] robot
string[] estimated
float64[] targets           # y_d targets
float64[] target_rates      # reference rate limits (+inf: step)
float64[] gains             # K_p
float64[] weights           # W_y (0: constraint off)
string[] parameters         # tunable task parameters
float64[] parameter_values
bool finished               # the run has ended
MeasurementInput[] measurement_inputs   # the DDS measurement inputs of the run
string[] measurements                   # the task's measurements: the layout of State.z ...
MeasurementHealth[] measurement_health  # each measurement since the previous diagnostics sample
