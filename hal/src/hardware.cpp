#include <tasc/hal/hardware.hpp>

#include <cstdio>

namespace tasc::hal {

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

bool RobotHardware::recover() {
  if (state_ != LifecycleState::error) return false;
  if (!on_recover()) return false;  // still in error
  fault_ = HardwareFault{};
  state_ = LifecycleState::unconfigured;
  return true;
}

bool RobotHardware::read(std::int64_t now_ns) {
  if (state_ != LifecycleState::active) return false;
  if (on_read(now_ns)) return true;
  state_ = LifecycleState::error;
  return false;
}

bool RobotHardware::write(std::int64_t now_ns, std::span<const double> velocity) {
  // In error the backend still writes (zero / quick stop): the drives must keep hearing it.
  if (state_ != LifecycleState::active && state_ != LifecycleState::error) return false;
  const bool ok = on_write(now_ns, velocity);
  if (!ok) state_ = LifecycleState::error;
  return ok && state_ == LifecycleState::active;
}

}  // namespace tasc::hal
