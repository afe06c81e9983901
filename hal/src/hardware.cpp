#include <tasc/hal/hardware.hpp>

#include <time.h>

#include <cerrno>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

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

bool RobotHardware::add_source(MeasurementSource& source, std::string& error) {
  const std::string name(source.name());
  if (state_ != LifecycleState::unconfigured) {
    error = "sensor '" + name + "': sources are added before configure()";
    return false;
  }
  if (static_cast<int>(sources_.size()) >= kMaxSources) {
    error = "sensor '" + name + "': more than " + std::to_string(kMaxSources) + " sources";
    return false;
  }
  if (name.empty()) {
    error = "a measurement source without a name";
    return false;
  }
  if (find_source(name)) {
    error = "sensor '" + name + "': a source of this name was added already";
    return false;
  }
  const int n = source.value_count();
  if (n < 0 || n > kMaxSourceValues) {
    error = "sensor '" + name + "': " + std::to_string(n) + " values, at most " +
            std::to_string(kMaxSourceValues);
    return false;
  }
  Source s;
  s.source = &source;
  s.latest.assign(static_cast<std::size_t>(n), MeasurementReading{});
  sources_.push_back(std::move(s));
  return true;
}

bool RobotHardware::add_source(std::unique_ptr<MeasurementSource> source, std::string& error) {
  if (!source) {
    error = "a null measurement source";
    return false;
  }
  if (!add_source(*source, error)) return false;
  sources_.back().owned = std::move(source);
  return true;
}

MeasurementSource* RobotHardware::find_source(std::string_view name) const {
  for (const auto& s : sources_)
    if (s.source->name() == name) return s.source;
  return nullptr;
}

int RobotHardware::measurement_index(std::string_view name) const {
  for (std::size_t i = 0; i < bound_.size(); ++i)
    if (bound_[i].name == name) return static_cast<int>(i);
  return -1;
}

bool RobotHardware::bind_measurements(const std::vector<MeasurementBinding>& bindings, std::string& error) {
  error.clear();
  const auto problem = [&](const MeasurementBinding& b, const std::string& sub, const std::string& what) {
    if (!error.empty()) error += '\n';
    error += (b.where.empty() ? std::string("hardware") : b.where) + ": error: field '" +
             (b.field.empty() ? "measurements." + b.measurement : b.field) + sub + "': " + what;
  };
  if (state_ != LifecycleState::unconfigured) {
    error = "hardware: measurements are bound before configure()";
    return false;
  }
  if (static_cast<int>(bindings.size()) > kMaxMeasurements) {
    error = "hardware: " + std::to_string(bindings.size()) + " measurements, at most " +
            std::to_string(kMaxMeasurements);
    return false;
  }
  std::vector<Bound> bound;
  for (std::size_t i = 0; i < bindings.size(); ++i) {
    const MeasurementBinding& b = bindings[i];
    if (b.measurement.empty()) {
      problem(b, "", "a measurement without a name");
      continue;
    }
    for (std::size_t j = 0; j < i; ++j)
      if (bindings[j].measurement == b.measurement) {
        problem(b, "",
                "measurement '" + b.measurement + "' bound twice (first at " + bindings[j].where + ")");
        break;
      }
    if (b.max_age_ns < 0) problem(b, ".max_age_ms", "negative");
    int source = -1;
    for (std::size_t s = 0; s < sources_.size(); ++s)
      if (sources_[s].source->name() == b.sensor) source = static_cast<int>(s);
    if (source < 0) {
      std::string known;
      for (const auto& s : sources_) known += (known.empty() ? "" : ", ") + std::string(s.source->name());
      problem(b, ".sensor",
              "unknown sensor '" + b.sensor + "' (known: " + (known.empty() ? "none" : known) + ")");
      continue;
    }
    const MeasurementSource& src = *sources_[static_cast<std::size_t>(source)].source;
    int value = -1;
    std::string known;
    for (int k = 0; k < src.value_count(); ++k) {
      if (src.value_name(k) == b.value) value = k;
      known += (known.empty() ? "" : ", ") + std::string(src.value_name(k));
    }
    if (value < 0) {
      problem(b, ".value",
              "sensor '" + b.sensor + "' has no value '" + b.value +
                  "' (its values: " + (known.empty() ? "none" : known) + ")");
      continue;
    }
    bound.push_back({b.measurement, source, value, b.max_age_ns});
  }
  if (!error.empty()) return false;
  bound_ = std::move(bound);
  readings_.fill(MeasurementReading{});
  ages_.fill(std::numeric_limits<std::int64_t>::max());
  return true;
}

bool RobotHardware::start_sources() {
  for (auto& s : sources_) {
    std::string e;
    if (!s.source->start(e)) {
      const std::string text =
          "sensor '" + std::string(s.source->name()) + "': " + (e.empty() ? "does not start" : e);
      set_fault(-1, 0, text.c_str());
      stop_sources();
      return false;
    }
    for (auto& r : s.latest) r = MeasurementReading{};
  }
  sources_started_ = true;
  have_read_ = false;
  for (std::size_t i = 0; i < bound_.size(); ++i) {
    readings_[i] = MeasurementReading{};
    ages_[i] = std::numeric_limits<std::int64_t>::max();
  }
  return true;
}

void RobotHardware::stop_sources() {
  for (auto& s : sources_) s.source->stop();
  sources_started_ = false;
}

bool RobotHardware::read_measurements(std::int64_t now_ns) {
  // A stamp up to one read period ahead is clock granularity (a frame received between the
  // backend's read and this one); further ahead it is a wrong clock: invalid.
  const std::int64_t ahead = have_read_ ? std::max<std::int64_t>(now_ns - last_read_ns_, 0) : 0;
  last_read_ns_ = now_ns;
  have_read_ = true;
  for (auto& s : sources_) {
    s.source->sample(now_ns, std::span<MeasurementReading>(s.latest));
    if (s.source->faulted()) {
      char b[sizeof fault_.message];
      std::snprintf(b, sizeof b, "sensor '%.*s': %s", static_cast<int>(s.source->name().size()),
                    s.source->name().data(), s.source->fault_text());
      set_fault(-1, 0, b);
      state_ = LifecycleState::error;
      on_stop_request(now_ns);  // quick stop on every drive from this cycle's write on
      return false;
    }
  }
  for (std::size_t i = 0; i < bound_.size(); ++i) {
    const Bound& b = bound_[i];
    MeasurementReading r =
        sources_[static_cast<std::size_t>(b.source)].latest[static_cast<std::size_t>(b.value)];
    const std::int64_t age = now_ns - r.stamp_ns;
    if (!std::isfinite(r.value)) r.valid = false;
    if (b.max_age_ns > 0 && age > b.max_age_ns) r.valid = false;
    if (age < -ahead) r.valid = false;
    readings_[i] = r;
    ages_[i] = age;
  }
  return true;
}

bool RobotHardware::configure() {
  if (state_ != LifecycleState::unconfigured) return false;
  return transition(on_configure(), LifecycleState::inactive);
}

bool RobotHardware::activate() {
  if (state_ != LifecycleState::inactive) return false;
  // The sources first (a DDS reader takes its time): once on_activate() has enabled the
  // drives, the bus must not fall silent (their heartbeat watch, SYNC) before the first cycle.
  if (!start_sources()) {
    state_ = LifecycleState::error;
    return false;
  }
  if (transition(on_activate(), LifecycleState::active)) return true;
  stop_sources();
  return false;
}

bool RobotHardware::deactivate() {
  if (state_ != LifecycleState::active) return false;
  stop_sources();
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
  if (sources_started_) stop_sources();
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
    case LifecycleState::error:
      if (sources_started_) stop_sources();
      return on_safe_stop();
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
  if (ok) return read_measurements(now_ns);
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
    if (m.stop_requests && m.stop_requests->load(std::memory_order_acquire) > 0) {
      hw.request_stop();  // this cycle's write is the quick stop
      return fail(now, "move: stopped by request");
    }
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
