# One fault in Diagnostics.faults.
string node   # "kernel", "runner", "dds"
uint32 code   # the fault bit
string text
