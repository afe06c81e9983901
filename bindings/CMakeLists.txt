add_subdirectory(runtime)
add_subdirectory(dds)
add_subdirectory(cli)
