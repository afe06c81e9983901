# DDS: the bridge with a real subscriber in-process, and tasc run / monitor / set across
# processes (loopback, the built-in configuration). Each test has a domain id of its own and
# each process a namespace of its own (rt/test<pid>/...), so parallel runs never meet.
add_executable(test_dds_bridge test_dds_bridge.cpp)
target_link_libraries(test_dds_bridge PRIVATE GTest::gtest_main tasc::dds)
tasc_warnings(test_dds_bridge)
gtest_discover_tests(test_dds_bridge TEST_PREFIX "dds." DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 120 LABELS dds ENVIRONMENT TASC_TEST_DDS_DOMAIN=150)

set(domain 160)
foreach(case state_matches_csv measurements_in_state late_diagnostics commands_reference commands_constraint_off_on commands_rejected
             commands_mode_rate_parameter no_delay_from_dds readme_example)
  add_test(NAME dds.cli.${case}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dds_cli_test.py $<TARGET_FILE:tasc> ${domain}
                   ${CMAKE_CURRENT_BINARY_DIR}/${case} ${case})
  set_tests_properties(dds.cli.${case} PROPERTIES TIMEOUT 120 LABELS dds PASS_REGULAR_EXPRESSION "PASS ${case}"
                                                  FAIL_REGULAR_EXPRESSION "FAIL:")
  math(EXPR domain "${domain} + 1")
endforeach()
# Its overrun comparison needs the cores to itself (no other test's load in its runs).
set_tests_properties(dds.cli.no_delay_from_dds PROPERTIES RUN_SERIAL TRUE TIMEOUT 180)

# The one JSON writer: tasc run --json and tasc monitor --json agree on NaN (null).
add_executable(test_json_output test_json_output.cpp)
target_link_libraries(test_json_output PRIVATE GTest::gtest_main tasc::dds tasc::loop tasc::json)
tasc_warnings(test_json_output)
gtest_discover_tests(test_json_output TEST_PREFIX "test_json_output." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# The cycle with telemetry and commands on, under the heap-allocation counter.
add_executable(test_dds_no_allocation test_dds_no_allocation.cpp)
target_link_libraries(test_dds_no_allocation PRIVATE GTest::gtest_main tasc_test_support tasc::dds tasc::task::rosta)
target_include_directories(test_dds_no_allocation PRIVATE ${PROJECT_SOURCE_DIR}/tests)
tasc_warnings(test_dds_no_allocation)
gtest_discover_tests(test_dds_no_allocation TEST_PREFIX "dds." DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 120 LABELS dds ENVIRONMENT TASC_TEST_DDS_DOMAIN=151)

# Commands into the RoSta loop: a burst gets one reply each, parameters within a finite
# range and checked against the task's model.
add_executable(test_dds_commands test_dds_commands.cpp)
target_link_libraries(test_dds_commands PRIVATE GTest::gtest_main tasc::dds tasc::task::rosta)
tasc_warnings(test_dds_commands)
gtest_discover_tests(test_dds_commands TEST_PREFIX "dds." DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 180 LABELS dds ENVIRONMENT TASC_TEST_DDS_DOMAIN=152)

# Measurements from another process (DdsMeasurementInput, DdsMeasurementPublisher): round trip,
# rejections with their counters, latest wins and never torn, sample() allocation-free.
add_executable(test_dds_measurement test_dds_measurement.cpp)
target_link_libraries(test_dds_measurement PRIVATE GTest::gtest_main tasc_test_support tasc::dds)
target_include_directories(test_dds_measurement PRIVATE ${PROJECT_SOURCE_DIR}/tests)
tasc_warnings(test_dds_measurement)
gtest_discover_tests(test_dds_measurement TEST_PREFIX "dds." DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 180 LABELS dds ENVIRONMENT TASC_TEST_DDS_DOMAIN=153)

# RealtimeSanitizer (clang-19): the measurement input's sample() in the real-time context while
# frames arrive over loopback. tests/dds/rtsan is a separate small project built by the test
# dds.rtsan.build (tests/support/rtsan-build.sh), which FAILS when clang-19 or its runtime is missing.
set(dds_rtsan_dir ${CMAKE_CURRENT_BINARY_DIR}/rtsan)
add_test(NAME dds.rtsan.build COMMAND bash ${PROJECT_SOURCE_DIR}/tests/support/rtsan-build.sh
         ${CMAKE_CURRENT_SOURCE_DIR}/rtsan ${dds_rtsan_dir} -DTASC_SOURCE_DIR=${PROJECT_SOURCE_DIR})
set_tests_properties(dds.rtsan.build PROPERTIES FIXTURES_SETUP dds_rtsan TIMEOUT 600 LABELS dds)
set(dds_rtsan_bin ${dds_rtsan_dir}/tasc-rtsan-dds-measurement)
tasc_cli_test(rtsan_dds_measurement_clean zero
  MATCH "DdsMeasurementInput::sample\\(\\) ran [0-9]+ times in RealtimeSanitizer's real-time context without a violation while 200 frames arrived"
  COMMAND ${dds_rtsan_bin} --domain 154)
# The check can fail: an allocation right after sample(), or a lock right before it, in the section aborts.
tasc_cli_test(rtsan_dds_measurement_catches_allocation nonzero
  MATCH "Real-time violation: intercepted call to real-time unsafe function `malloc` in real-time context"
        "Stack trace" "in operator new" "rtsan_measurement_input.cpp"
  COMMAND ${dds_rtsan_bin} --domain 154 --allocate-in-section)
tasc_cli_test(rtsan_dds_measurement_catches_lock nonzero
  MATCH "Real-time violation: intercepted call to real-time unsafe function `pthread_mutex_lock`"
        "in std::mutex::lock" "rtsan_measurement_input.cpp"
  COMMAND ${dds_rtsan_bin} --domain 154 --lock-in-section)
set_tests_properties(cli.rtsan_dds_measurement_clean cli.rtsan_dds_measurement_catches_allocation
                     cli.rtsan_dds_measurement_catches_lock
                     PROPERTIES FIXTURES_REQUIRED dds_rtsan LABELS dds TIMEOUT 120)

# The state topics' QoS against ROS 2's: default and sensor-data subscriptions match, a reliable
# reader that never takes costs the RoSta loop nothing (counts, no timing).
add_executable(test_dds_qos test_dds_qos.cpp)
target_link_libraries(test_dds_qos PRIVATE GTest::gtest_main tasc::dds tasc::task::rosta)
tasc_warnings(test_dds_qos)
gtest_discover_tests(test_dds_qos TEST_PREFIX "dds." DISCOVERY_TIMEOUT 30
                     PROPERTIES TIMEOUT 120 LABELS "dds;ros2" ENVIRONMENT TASC_TEST_DDS_DOMAIN=155)

# ROS 2 (docs/ros2.md). The tasc_msgs interface package (bindings/ros2/tasc_msgs) agrees with
# tasc's IDL field by field, and with ROS 2's own JointState / Header / Time (tests/dds/ros2/ros2_msgs);
# the check fails on drift (each kind of change made to a copy).
set(ros2_dir ${CMAKE_CURRENT_SOURCE_DIR}/ros2)
set(ros2_msg_idl /usr/bin/python3 ${ros2_dir}/msg_idl.py)
set(ros2_deps --dep ${ros2_dir}/ros2_msgs/builtin_interfaces --dep ${ros2_dir}/ros2_msgs/std_msgs
              --dep ${ros2_dir}/ros2_msgs/sensor_msgs)
add_test(NAME dds.ros2.msg_matches_idl
         COMMAND ${ros2_msg_idl} check ${PROJECT_SOURCE_DIR}/bindings/dds/idl/tasc_msgs.idl
                 --package ${PROJECT_SOURCE_DIR}/bindings/ros2/tasc_msgs ${ros2_deps})
add_test(NAME dds.ros2.joint_state_idl_matches_msg
         COMMAND ${ros2_msg_idl} check ${ros2_dir}/sensor_msgs_joint_state.idl ${ros2_deps})
set_tests_properties(dds.ros2.msg_matches_idl dds.ros2.joint_state_idl_matches_msg
                     PROPERTIES LABELS "dds;ros2" TIMEOUT 60 PASS_REGULAR_EXPRESSION "^OK " FAIL_REGULAR_EXPRESSION "DRIFT|FAIL")
add_test(NAME dds.ros2.msg_drift_detected
         COMMAND /usr/bin/python3 ${ros2_dir}/drift_test.py ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/ros2_drift)
set_tests_properties(dds.ros2.msg_drift_detected PROPERTIES LABELS "dds;ros2" TIMEOUT 120
                     PASS_REGULAR_EXPRESSION "PASS drift" FAIL_REGULAR_EXPRESSION "FAIL:")

# A subscriber built from ROS 2 definitions only (not tasc's IDL): JointState from the hand-written
# IDL, State, Command and CommandReply from the IDL msg_idl.py writes from their .msg; @final, no type
# information. command_session: the ros2 topic pub session of docs/ros2.md, as written there.
find_package(CycloneDDS REQUIRED)
set(ros2_state_idl ${CMAKE_CURRENT_BINARY_DIR}/ros2_idl/ros2_tasc_msgs_from_msg.idl)
set(ros2_pkg ${PROJECT_SOURCE_DIR}/bindings/ros2/tasc_msgs)
add_custom_command(OUTPUT ${ros2_state_idl}
                   COMMAND ${ros2_msg_idl} idl --package ${ros2_pkg} tasc_msgs/msg/State tasc_msgs/msg/Command
                           tasc_msgs/msg/CommandReply -o ${ros2_state_idl}
                   DEPENDS ${ros2_dir}/msg_idl.py ${ros2_pkg}/msg/State.msg ${ros2_pkg}/msg/Command.msg
                           ${ros2_pkg}/msg/NamedValue.msg ${ros2_pkg}/msg/CommandReply.msg
                   COMMENT "tasc_msgs State, Command, CommandReply .msg -> IDL (as rmw_cyclonedds has them)")
idlc_generate(TARGET tasc_ros2_joint_state_types FILES ${ros2_dir}/sensor_msgs_joint_state.idl
              DEFAULT_EXTENSIBILITY final NO_TYPE_INFO)
idlc_generate(TARGET tasc_ros2_state_types FILES ${ros2_state_idl} DEFAULT_EXTENSIBILITY final NO_TYPE_INFO)
add_executable(tasc-ros2-subscriber ros2/ros2_subscriber.c)
target_link_libraries(tasc-ros2-subscriber PRIVATE tasc_ros2_joint_state_types tasc_ros2_state_types
                                                   CycloneDDS::ddsc m)
tasc_warnings(tasc-ros2-subscriber)
# ... against a real `tasc run --dds`, configured with the CYCLONEDDS_URI of docs/ros2.md.
set(domain 190)
foreach(case joint_states_default_qos joint_states_sensor_data_qos state_default_qos stopped_reliable_subscriber
             command_session)
  add_test(NAME dds.ros2.${case}
           COMMAND /usr/bin/python3 ${ros2_dir}/ros2_cli_test.py $<TARGET_FILE:tasc> $<TARGET_FILE:tasc-ros2-subscriber>
                   ${PROJECT_SOURCE_DIR}/docs/ros2.md ${domain} ${CMAKE_CURRENT_BINARY_DIR}/ros2_${case} ${case})
  set_tests_properties(dds.ros2.${case} PROPERTIES TIMEOUT 180 LABELS "dds;ros2" PASS_REGULAR_EXPRESSION "PASS ${case}"
                                                  FAIL_REGULAR_EXPRESSION "FAIL:")
  math(EXPR domain "${domain} + 1")
endforeach()
