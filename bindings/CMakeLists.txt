add_subdirectory(runtime)
add_subdirectory(cli)
add_subdirectory(c)
add_subdirectory(python)
