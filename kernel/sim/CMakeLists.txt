# The simulated world room (header-only): true chi_u, teaching, start, noise, blackouts,
# sensor timing and the simulated sensors (tasc/sim/world.hpp), and the world as a hal
# measurement source (tasc/sim/world_source.hpp). It may include the kernel and hal's
# interfaces; hal includes nothing of it.
add_library(tasc_sim INTERFACE)
add_library(tasc::sim ALIAS tasc_sim)
target_include_directories(tasc_sim INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tasc_sim INTERFACE tasc::kernel tasc::hal)
