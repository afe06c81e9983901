# The counters of one DDS measurement input (Diagnostics.measurement_inputs): samples received,
# accepted and rejected (all, and by kind).
string sensor
string topic
uint64 received
uint64 accepted
uint64 rejected         # all kinds
uint64 wrong_source     # source is not the sensor
uint64 too_many_values  # more than 64
uint64 unknown_name     # a value name not configured
uint64 duplicate_name
uint64 not_finite       # a valid value NaN or inf
uint64 stamp_missing    # stamp_ns <= 0
uint64 stamp_future     # later than the receiver's clock allows
uint64 stamp_older      # older than the newest accepted sample's
uint64 last_frame       # of the newest accepted sample
int64 last_stamp_ns     # its capture stamp
string last_rejection   # what was wrong with the newest rejected sample
