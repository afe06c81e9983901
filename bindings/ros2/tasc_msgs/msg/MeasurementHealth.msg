# One task measurement in the states since the previous diagnostics sample.
string name             # the task's measurement ("a.force_z")
string source           # what it is bound to: "sensor.value" ("ft.fz"), or "chi_q"
uint64 states           # states since the previous diagnostics sample
uint64 valid            # of those, with the measurement valid
float64 valid_fraction  # valid / states (NaN when no state came)
float64 max_age         # s, the largest age of a valid reading among them (NaN when none was valid)
