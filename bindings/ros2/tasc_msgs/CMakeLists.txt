# tasc_msgs: the ROS 2 interface package of tasc's DDS topics (docs/ros2.md). Built by colcon in a
# ROS 2 workspace, not by tasc's own build. Every .msg is, field by field, the struct of the same
# name in bindings/dds/idl/tasc_msgs.idl (tasc_msgs::msg::dds_::<Name>_); the test
# dds.ros2.msg_matches_idl checks that, and that this list names every file of msg/.
cmake_minimum_required(VERSION 3.8)
project(tasc_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/State.msg"
  "msg/Fault.msg"
  "msg/MeasurementInput.msg"
  "msg/MeasurementHealth.msg"
  "msg/DriveState.msg"
  "msg/Diagnostics.msg"
  "msg/NamedValue.msg"
  "msg/Command.msg"
  "msg/CommandReply.msg"
  "msg/MeasurementValue.msg"
  "msg/Measurement.msg"
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
