# One drive in Diagnostics.drives.
string name
string state  # "enabled", "zero (hold)", "zero (stop)", "zero (fault)"
