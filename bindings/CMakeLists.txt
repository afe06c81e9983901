add_subdirectory(dds)
add_subdirectory(cli)
add_subdirectory(c)
add_subdirectory(python)
