# The C API: the C example program (pure C) runs and converges; the API's errors; no heap
# allocation in tasc_kernel_step (the counting malloc of tests/support).
foreach(task rosta tripod_laser)
  add_test(NAME c.example_${task}
           COMMAND bash ${run_and_match} zero "^task ${task}: chi_q" "^${task}: converged after 20.00 s"
                   -- $<TARGET_FILE:tasc-c-example> ${task} 20 1000)
  set_tests_properties(c.example_${task} PROPERTIES TIMEOUT 120)
endforeach()
add_test(NAME c.example_unknown_task
         COMMAND bash ${run_and_match} nonzero "unknown name \\(unknown task 'nosuchtask' \\(compiled tasks: rosta"
                 -- $<TARGET_FILE:tasc-c-example> nosuchtask)

add_executable(test_c_api test_c_api.cpp)
target_link_libraries(test_c_api PRIVATE GTest::gtest_main tasc_test_support tasc::c)
tasc_warnings(test_c_api)
gtest_discover_tests(test_c_api TEST_PREFIX "c." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
