# tasc-simcart (simulated CiA 402 drives on a CAN interface) and tasc-canopen-hil (the
# master-side hardware-in-the-loop client), dynamically linked and, for the HIL VM that
# has no shared libraries, as fully static *-static variants.
add_library(tasc_hal_tools_objects OBJECT hil_runner.cpp control_socket.cpp simcart_runner.cpp)
target_link_libraries(tasc_hal_tools_objects PRIVATE tasc_hal_simulated_objects CLI11::CLI11)
tasc_warnings(tasc_hal_tools_objects)

# The simulated cart's runner for `tasc simcart` (bindings/cli: the same cart with the true world).
add_library(tasc_simcart_runner STATIC simcart_runner.cpp control_socket.cpp)
target_include_directories(tasc_simcart_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tasc_simcart_runner PUBLIC tasc::hal_simulated CLI11::CLI11)
tasc_warnings(tasc_simcart_runner)
add_library(tasc::simcart_runner ALIAS tasc_simcart_runner)

foreach(tool simcart canopen_hil)
  string(REPLACE "_" "-" name "tasc-${tool}")
  add_executable(${name} ${tool}.cpp $<TARGET_OBJECTS:tasc_hal_tools_objects>)
  target_link_libraries(${name} PRIVATE tasc::hal_simulated CLI11::CLI11)
  tasc_warnings(${name})
endforeach()

find_library(TASC_YAML_CPP_STATIC NAMES libyaml-cpp.a)
option(TASC_HAL_STATIC_TOOLS "Build tasc-simcart-static and tasc-canopen-hil-static (-static)" ON)
if(TASC_HAL_STATIC_TOOLS)
  if(NOT TASC_YAML_CPP_STATIC)
    message(FATAL_ERROR "TASC_HAL_STATIC_TOOLS needs libyaml-cpp.a (package libyaml-cpp-dev); or -DTASC_HAL_STATIC_TOOLS=OFF")
  endif()
  foreach(tool simcart canopen_hil)
    string(REPLACE "_" "-" name "tasc-${tool}")
    add_executable(${name}-static ${tool}.cpp $<TARGET_OBJECTS:tasc_hal_tools_objects> $<TARGET_OBJECTS:tasc_hal_objects>
                   $<TARGET_OBJECTS:tasc_hal_simulated_objects>)
    target_include_directories(${name}-static PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include
                                                      ${CMAKE_CURRENT_SOURCE_DIR}/../simulated/include)
    target_link_libraries(${name}-static PRIVATE CLI11::CLI11 ${TASC_YAML_CPP_STATIC})
    target_link_options(${name}-static PRIVATE -static)
    tasc_warnings(${name}-static)
  endforeach()
endif()
