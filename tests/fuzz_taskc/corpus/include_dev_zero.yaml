# Error: an include entry that names a device.
task: include_dev_zero
include: [/dev/zero]
