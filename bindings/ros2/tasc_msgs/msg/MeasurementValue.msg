# One named value of a Measurement.
string name    # one of the value names the receiver is configured with ("u0", "v0", "fz")
float64 value  # SI units (pixels for image features); finite when valid
bool valid     # the sender's verdict: false for a feature point out of view, ...
