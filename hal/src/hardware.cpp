#include <tasc/hal/hardware.hpp>

#include <time.h>

#include <cerrno>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tasc::hal {

std::int64_t MonotonicClock::now_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

void MonotonicClock::sleep_ns(std::int64_t ns) {
  timespec t{static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
  clock_nanosleep(CLOCK_MONOTONIC, 0, &t, nullptr);
}

void MonotonicClock::sleep_until_ns(std::int64_t t_ns) {
  timespec t{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, nullptr) == EINTR) {
  }
}

const char* to_string(LifecycleState s) {
  switch (s) {
    case LifecycleState::unconfigured: return "unconfigured";
    case LifecycleState::inactive: return "inactive";
    case LifecycleState::active: return "active";
    case LifecycleState::error: return "error";
  }
  return "?";
}

const char* to_string(DriveState s) {
  switch (s) {
    case DriveState::disabled: return "disabled";
    case DriveState::enabling: return "enabling";
    case DriveState::enabled: return "enabled";
    case DriveState::stopping: return "stopping";
    case DriveState::fault: return "fault";
  }
  return "?";
}

void RobotHardware::set_fault(int drive, std::uint32_t code, const char* message) {
  fault_.active = true;
  fault_.drive = drive;
  fault_.code = code;
  std::snprintf(fault_.message.data(), fault_.message.size(), "%s", message);
}

bool RobotHardware::transition(bool ok, LifecycleState next) {
  if (!ok) {
    if (!fault_.active) set_fault(-1, 0, "transition failed");
    state_ = LifecycleState::error;
    return false;
  }
  state_ = next;
  return true;
}

bool RobotHardware::configure() {
  if (state_ != LifecycleState::unconfigured) return false;
  return transition(on_configure(), LifecycleState::inactive);
}

bool RobotHardware::activate() {
  if (state_ != LifecycleState::inactive) return false;
  return transition(on_activate(), LifecycleState::active);
}

bool RobotHardware::deactivate() {
  if (state_ != LifecycleState::active) return false;
  return transition(on_deactivate(), LifecycleState::inactive);
}

void RobotHardware::set_cart(const CartGeometry& g) {
  odometry_ = WheelOdometry(g);
  has_cart_ = true;
}

bool RobotHardware::set_cart_pose(double x, double y, double heading, std::int64_t now_ns) {
  if (!has_cart_) return false;
  const int n = drive_count();
  const DriveFeedback l = drive(n - 2), r = drive(n - 1);
  if (!l.valid || !r.valid) return false;
  odometry_.reset(x, y, heading, l.position, r.position, now_ns);
  return true;
}

bool RobotHardware::honour_stop_request(std::int64_t now_ns) {
  if (state_ != LifecycleState::active || !stop_request_.load(std::memory_order_acquire)) return false;
  set_fault(-1, 0, "stop requested (zero velocity / quick stop until recover)");
  state_ = LifecycleState::error;
  on_stop_request(now_ns);
  return true;
}

bool RobotHardware::recover() {
  if (state_ != LifecycleState::error) return false;
  if (!on_recover()) return false;  // still in error
  fault_ = HardwareFault{};
  stop_request_.store(false, std::memory_order_release);
  state_ = LifecycleState::unconfigured;
  return true;
}

bool RobotHardware::safe_stop() {
  switch (state_) {
    case LifecycleState::active: return deactivate();
    case LifecycleState::unconfigured: return true;
    case LifecycleState::inactive:
    case LifecycleState::error: return on_safe_stop();
  }
  return false;
}

bool RobotHardware::read(std::int64_t now_ns) {
  if (honour_stop_request(now_ns) || state_ != LifecycleState::active) return false;
  const bool ok = on_read(now_ns);
  if (has_cart_) {
    const int n = drive_count();
    const DriveFeedback l = drive(n - 2), r = drive(n - 1);
    if (l.valid && r.valid) {  // the first valid wheel angles: the cart at the origin, until set_cart_pose()
      if (odometry_.pose().valid)
        odometry_.update(l.position, r.position, now_ns);
      else
        odometry_.reset(0, 0, 0, l.position, r.position, now_ns);
    }
  }
  if (ok) return true;
  state_ = LifecycleState::error;
  return false;
}

bool RobotHardware::write(std::int64_t now_ns, std::span<const double> velocity) {
  // In error the backend still writes (zero / quick stop): the drives must keep hearing it.
  if (state_ != LifecycleState::active && state_ != LifecycleState::error) return false;
  honour_stop_request(now_ns);
  const bool ok = on_write(now_ns, velocity);
  if (!ok) state_ = LifecycleState::error;
  return ok && state_ == LifecycleState::active;
}

bool move_drives_to(RobotHardware& hw, Clock& clock, std::span<const double> target, const MoveSettings& m,
                    std::string& error, std::int64_t* last_write_ns) {
  const int n = hw.drive_count();
  if (static_cast<int>(target.size()) != n) {
    error = "move: " + std::to_string(target.size()) + " targets for " + std::to_string(n) + " drives";
    return false;
  }
  std::array<double, kMaxDrives> v{};
  const std::span<const double> cmd(v.data(), static_cast<std::size_t>(n));
  const std::int64_t start = clock.now_ns(), end = start + static_cast<std::int64_t>(m.timeout_s * 1e9);
  std::int64_t next = start;
  int stale = 0;
  // Every way out writes in the cycle it decides in: zero, and quick stop to every drive
  // once the hardware is in error (a fault detected in read() reaches the drives now).
  const auto fail = [&](std::int64_t now, std::string what) {
    v.fill(0.0);
    hw.write(now, cmd);
    if (last_write_ns) *last_write_ns = now;
    error = std::move(what);
    return false;
  };
  for (;;) {
    const std::int64_t now = clock.now_ns();
    if (!hw.read(now)) return fail(now, "move: " + hw.fault().text());
    double worst = 0;
    bool fresh = true;  // a bus may not have answered this cycle's SYNC yet: hold the command
    for (int i = 0; i < n; ++i) fresh = fresh && hw.drive(i).valid;
    stale = fresh ? 0 : stale + 1;
    if (stale > 50) return fail(now, "move: no valid drive positions for 50 periods");
    for (int i = 0; fresh && i < n; ++i) {
      const DriveFeedback f = hw.drive(i);
      const double e = target[static_cast<std::size_t>(i)] - f.position;
      worst = std::max(worst, std::abs(e));
      v[static_cast<std::size_t>(i)] = std::clamp(m.gain * e, -m.max_velocity[static_cast<std::size_t>(i)],
                                                  m.max_velocity[static_cast<std::size_t>(i)]);
    }
    const bool there = fresh && worst <= m.tolerance;
    if (there) v.fill(0.0);
    if (now > end && !there)
      return fail(now, "move: not within " + std::to_string(m.tolerance) + " rad of the target after " +
                           std::to_string(m.timeout_s) + " s (worst " + std::to_string(worst) + " rad)");
    const bool ok = hw.write(now, cmd);
    if (last_write_ns) *last_write_ns = now;
    if (!ok) {
      error = "move: " + hw.fault().text();  // this write was the quick stop already
      return false;
    }
    if (there) return true;
    next = skip_missed_periods(next + m.period_ns, clock.now_ns(), m.period_ns);
    clock.sleep_until_ns(next);
  }
}

}  // namespace tasc::hal
