# Error: an include entry that names a directory.
task: include_directory
include: [.]
