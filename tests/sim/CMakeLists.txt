# The simulated world room (kernel/sim): the world, its sensor timing, the world as a hal
# measurement source on the sim backend, the world behind a bus (BusCell, `tasc simcart`).
tasc_test(test_world tasc::sim tasc::task::rosta)
tasc_test(test_bus_cell tasc::sim tasc::task::rosta)
