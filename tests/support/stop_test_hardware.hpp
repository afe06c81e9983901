// A test's sim backend for the stop on request (kernel/loop stop.hpp): it raises the stop
// requests itself at given simulated times (as a signal handler would count them), so that a
// stop comes at an exact cycle; it can refuse to be put at the start pose (like real drives:
// the start move and its confirmation follow), and it records whether the quick stop reached
// it and the commands written after a time.
#pragma once

#include <tasc/hal/sim_backend.hpp>
#include <tasc/loop/hardware_setup.hpp>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>

namespace tasc::test {

/// A stop request the test hardware raises: the counter set to `requests` at the first read
/// at or after t (s of simulated time, the loop's hardware time); t < 0: never.
struct StopRaise {
  double t = -1;
  int requests = 0;
};

class StopTestSim : public hal::SimBackend {
 public:
  using SimBackend::SimBackend;
  using Raise = StopRaise;
  static inline std::atomic<int> requests{0}, signal{0};
  static inline std::array<Raise, 2> raise{Raise{}, Raise{}};
  static inline bool refuse_start_pose = false;
  static inline bool quick_stop_seen = false;
  static inline std::int64_t writes = 0;
  static inline double largest_write = 0;  // |velocity| of every write so far

  static void reset() {
    requests = 0, signal = 0;
    raise = {Raise{}, Raise{}};
    refuse_start_pose = false, quick_stop_seen = false;
    writes = 0, largest_write = 0;
  }
  bool set_initial_positions(std::span<const double> p) override {
    return !refuse_start_pose && SimBackend::set_initial_positions(p);
  }

 protected:
  bool on_read(std::int64_t now_ns) override {
    for (const Raise& r : raise)
      if (r.t >= 0 && static_cast<double>(now_ns) >= r.t * 1e9 && requests.load() < r.requests) {
        int none = 0;
        signal.compare_exchange_strong(none, 15);  // SIGTERM
        requests.store(r.requests);
      }
    return SimBackend::on_read(now_ns);
  }
  bool on_write(std::int64_t now_ns, std::span<const double> v) override {
    if (stop_requested()) quick_stop_seen = true;
    ++writes;
    for (double x : v) largest_write = std::max(largest_write, std::abs(x));
    return SimBackend::on_write(now_ns, v);
  }
};

/// OpenHardware for ClosedLoop: a StopTestSim in the built-in sim's place.
inline loop::BoundHardware open_stop_test_sim(const loop::RunSettings&, const loop::RobotLayout& l) {
  loop::BoundHardware b;
  b.hw = std::make_unique<StopTestSim>(hal::SimulatedRobotConfig{
      .joints = l.joints, .cart = l.cart, .wheel_radius = l.wheel_radius, .track = l.track});
  for (int j = 0; j < b.hw->drive_count(); ++j) b.drive_of_actuator.push_back(j);
  b.built_in = true;
  return b;
}

}  // namespace tasc::test
