# tasc::dds: the loop's state over Eclipse Cyclone DDS (C API, Debian cyclonedds-dev and
# cyclonedds-tools for idlc), validated commands back in, and measurements from other processes
# (a hal::MeasurementSource). docs/dds.md.
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET tasc_dds_msgs FILES idl/tasc_msgs.idl DEFAULT_EXTENSIBILITY final)
add_library(tasc_dds STATIC src/participant.cpp src/command_validation.cpp src/bridge.cpp src/measurement.cpp src/run_inputs.cpp src/json.cpp)
add_library(tasc::dds ALIAS tasc_dds)
target_include_directories(tasc_dds PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(tasc_dds PUBLIC tasc_dds_msgs CycloneDDS::ddsc tasc::hal tasc::loop)
target_link_libraries(tasc_dds PRIVATE tasc::json)
tasc_warnings(tasc_dds)
