# Error: an include entry that names an empty name.
task: include_empty_name
include: [""]
