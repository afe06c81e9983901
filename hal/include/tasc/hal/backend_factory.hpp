// The backend a hal configuration names: `sim` (SimBackend) or `socketcan` (CanopenBackend on
// its own SocketCanBus and CLOCK_MONOTONIC). The CANopen sensor nodes of the configuration are
// sources of the backend already; other sources (a DDS input, the simulated world) are added
// with add_source() and the measurements bound with
// bind_measurements(config.measurement_bindings(), error) before configure().
#pragma once

#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/hardware.hpp>

#include <memory>

namespace tasc::hal {

std::unique_ptr<RobotHardware> make_hardware(const HalConfig& config);

}  // namespace tasc::hal
