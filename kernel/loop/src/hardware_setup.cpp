#include <tasc/hal/canopen_backend.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/loop/hardware_setup.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace tasc::loop {

std::unique_ptr<hal::RobotHardware> simulated_hardware(const RobotLayout& l) {
  return std::make_unique<hal::SimBackend>(hal::SimulatedRobotConfig{
      .joints = l.joints, .cart = l.cart, .wheel_radius = l.wheel_radius, .track = l.track});
}

std::unique_ptr<hal::RobotHardware> open_hardware(const RunSettings& s, const RobotLayout& l) {
  if (s.hal_config.empty()) return simulated_hardware(l);
  hal::HalConfig c;
  try {
    c = hal::load_hal_config(s.hal_config);
  } catch (const hal::ConfigError& e) {
    throw std::invalid_argument(e.what());
  }
  const auto fail = [&](const std::string& field, const std::string& what) {
    throw std::invalid_argument(c.error_prefix(field) + what);
  };
  const auto count = [](int n, const char* what) {
    return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
  };
  if (c.joint_count() != l.joints || c.wheel_count() != (l.cart ? 2 : 0))
    fail("drives", count(c.joint_count(), "joint drive") + " and " + count(c.wheel_count(), "wheel drive") +
                       ", the task '" + l.task + "' needs " + count(l.joints, "joint drive") + " and " +
                       count(l.cart ? 2 : 0, "wheel drive"));
  if (l.cart) {
    const auto same = [&](double file, double task, const char* field) {
      if (std::abs(file - task) > 1e-12 * std::max(1.0, std::abs(task))) {
        std::ostringstream w;
        w << file << " m, but the task '" << l.task << "' models " << task << " m";
        fail(field, w.str());
      }
    };
    same(c.cart.wheel_radius, l.wheel_radius, "cart.wheel_radius");
    same(c.cart.track, l.track, "cart.track");
  }
  if (c.backend == hal::BackendKind::socketcan) {
    // The master sends one SYNC per cycle: the SYNC period is the control period.
    if (std::abs(c.canopen.sync_period_s * s.rate - 1.0) > 1e-9) {
      std::ostringstream w;
      w << c.canopen.sync_period_s * 1e3 << " ms (" << 1.0 / c.canopen.sync_period_s
        << " Hz) is the control period, but the run's rate is " << s.rate << " Hz (--rate)";
      fail("canopen.sync_period_ms", w.str());
    }
    if (!s.realtime)
      fail("backend", "socketcan runs on the bus's clock: it needs real-time pacing (no --fast)");
  }
  return hal::make_hardware(c);
}

}  // namespace tasc::loop
