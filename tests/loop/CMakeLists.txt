# The loop room (kernel/loop): the closed loop of `tasc run` on the built-in sim backend.
# (tests/hal/test_closed_loop_hardware: the loop on hal configurations; tests/realtime: paced.)
tasc_test(test_closed_loop tasc::loop)
tasc_test(test_loop_sensor_timing tasc::loop)
tasc_test(test_measurement_health tasc::loop tasc::json)
tasc_test(test_loop_stop tasc::loop tasc::task::rosta)
tasc_test(test_cell_config tasc::loop)
