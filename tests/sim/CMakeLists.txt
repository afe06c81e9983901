# The simulated world room (kernel/sim): the world, its sensor timing, the world as a hal
# measurement source on the sim backend.
tasc_test(test_world tasc::sim tasc::task::rosta)
