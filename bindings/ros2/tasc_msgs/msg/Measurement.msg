# /<ns>/measurements/<sensor> (DDS rt/<ns>/measurements/<sensor>): measurements produced by another
# process (a vision process's image features), read by the run's kind: dds sensor. Best effort,
# volatile, keep last 1. docs/dds.md, "Measurement input".
string source               # the sensor's name in the hal configuration ("camera")
int64 stamp_ns              # capture time, CLOCK_MONOTONIC of the sender's host (> 0)
uint64 frame                # frame sequence number of the sender (1, 2, ...)
MeasurementValue[] values   # any subset of the configured names, each at most once
