# The hardware abstraction: the RobotHardware interface and lifecycle with its measurement
# sources, the `sim` backend (SimulatedRobot), the CANopen/CiA 402 master with its sensor
# nodes and its SocketCAN transport, the hardware configuration file and the backend factory
# (tasc::hal, production); the HIL helpers -- simulated drives and sensor nodes, the frame
# recorder -- in tasc::hal_simulated (hal/simulated); and the tools tasc-simcart and
# tasc-canopen-hil.
set(tasc_hal_sources
  src/simulated_robot.cpp
  src/wheel_odometry.cpp
  src/hardware.cpp
  src/sim_backend.cpp
  src/yaml_reader.cpp
  src/hal_config.cpp
  src/drive_plan.cpp
  src/canopen_backend.cpp
  src/backend_factory.cpp
  src/socketcan_bus.cpp
  src/can_interface_status.cpp
  src/canopen/protocol.cpp
  src/canopen/cia402.cpp
  src/canopen/can_bus.cpp
  src/canopen/master.cpp
  src/canopen/sensor_node.cpp
  src/canopen/eds.cpp
)
# One set of objects for the ordinary library and for the statically linked tools.
add_library(tasc_hal_objects OBJECT ${tasc_hal_sources})
target_include_directories(tasc_hal_objects PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(tasc_hal_objects PRIVATE $<TARGET_PROPERTY:yaml-cpp,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_features(tasc_hal_objects PUBLIC cxx_std_20)
tasc_warnings(tasc_hal_objects)

add_library(tasc_hal STATIC $<TARGET_OBJECTS:tasc_hal_objects>)
add_library(tasc::hal ALIAS tasc_hal)
target_include_directories(tasc_hal PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(tasc_hal PUBLIC cxx_std_20)
target_link_libraries(tasc_hal PRIVATE yaml-cpp)

# The HIL helpers, never in the production library: what tasc-simcart plays on the bus and
# what the tests and the HIL client talk to (tests/hal: hal.production_has_no_simulation).
set(tasc_hal_simulated_sources
  simulated/src/simulated_drive.cpp
  simulated/src/simulated_sensor_node.cpp
  simulated/src/frame_recorder.cpp
)
add_library(tasc_hal_simulated_objects OBJECT ${tasc_hal_simulated_sources})
target_include_directories(tasc_hal_simulated_objects PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/simulated/include>)
target_link_libraries(tasc_hal_simulated_objects PUBLIC tasc_hal_objects)
tasc_warnings(tasc_hal_simulated_objects)
add_library(tasc_hal_simulated STATIC $<TARGET_OBJECTS:tasc_hal_simulated_objects>)
add_library(tasc::hal_simulated ALIAS tasc_hal_simulated)
target_include_directories(tasc_hal_simulated PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/simulated/include>)
target_link_libraries(tasc_hal_simulated PUBLIC tasc_hal)

add_subdirectory(tools)
