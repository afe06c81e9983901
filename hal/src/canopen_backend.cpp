#include <tasc/hal/canopen_backend.hpp>

#include <cstdio>

#include <array>
#include <string>

namespace tasc::hal {

CanopenBackend::CanopenBackend(const HalConfig& config, canopen::CanBus& bus, Clock& clock)
    : config_(config), master_(config, bus), clock_(clock) {
  if (config.wheel_count() == 2) set_cart(config.cart);
  for (int k = 0; k < master_.sensor_count(); ++k) {
    std::string e;
    if (!add_source(master_.sensor(k), e)) set_fault(-1, 0, e.c_str());  // the configuration rules this out
  }
}

CanopenBackend::~CanopenBackend() {
  // The safety net of every exit path that did not stop the drives (an exception between
  // activate() and deactivate()): the bus and the clock outlive the backend.
  if (master_.phase() != canopen::MasterPhase::idle && !master_.stopped()) stop_drives();
}

bool CanopenBackend::stop_drives() {
  if (master_.stopped()) return master_.stop_timeout_node() == 0;
  const std::array<double, kMaxDrives> zero{};
  const std::span<const double> v(zero.data(), static_cast<std::size_t>(master_.drive_count()));
  const std::int64_t period = period_ns();
  master_.shutdown(clock_.now_ns());
  // On the cycle's schedule: the first step one period after the last write.
  std::int64_t next = last_write_ns_ >= 0
                          ? skip_missed_periods(last_write_ns_ + period, clock_.now_ns(), period)
                          : clock_.now_ns();
  while (master_.stopping()) {
    clock_.sleep_until_ns(next);
    const std::int64_t now = clock_.now_ns();
    master_.read(now);
    if (!master_.stopping()) break;
    master_.write(now, v);
    last_write_ns_ = now;
    next = skip_missed_periods(next + period, clock_.now_ns(), period);
  }
  if (master_.stopped() && master_.stop_timeout_node() != 0) {
    char b[160];
    std::snprintf(b, sizeof b, "canopen: stop sequence: '%s' timed out after %d ms, node %d did not follow",
                  canopen::to_string(master_.stop_timeout_step()), config_.canopen.stop_timeout_ms,
                  master_.stop_timeout_node());
    int index = -1;
    for (int i = 0; i < master_.drive_count(); ++i)
      if (config_.drives[static_cast<std::size_t>(i)].node_id == master_.stop_timeout_node()) index = i;
    if (!fault().active) set_fault(index, 0, b);
    return false;
  }
  consumers_off_ = master_.stopped();
  return master_.stopped();
}

DriveFeedback CanopenBackend::drive(int i) const {
  using canopen::Cia402State;
  const canopen::DriveFeedback& m = master_.drive(i);
  DriveFeedback f;
  f.position = m.position;
  f.velocity = m.velocity;
  f.valid = m.valid;
  f.stamp_ns = m.stamp_ns;
  switch (m.state) {
    case Cia402State::operation_enabled: f.state = DriveState::enabled; break;
    case Cia402State::ready_to_switch_on:
    case Cia402State::switched_on: f.state = DriveState::enabling; break;
    case Cia402State::quick_stop_active: f.state = DriveState::stopping; break;
    case Cia402State::fault_reaction_active:
    case Cia402State::fault: f.state = DriveState::fault; break;
    default: f.state = DriveState::disabled; break;
  }
  if (f.state == DriveState::fault) f.fault_code = m.last_emcy_code;
  return f;
}

bool CanopenBackend::report_master_fault() {
  const canopen::Fault& k = master_.fault();
  int index = -1;
  for (int i = 0; i < master_.drive_count(); ++i)
    if (config_.drives[static_cast<std::size_t>(i)].node_id == k.node) index = i;
  char b[256];
  std::snprintf(b, sizeof b, "canopen: %s, node %d, code 0x%04X, error register 0x%02X",
                canopen::to_string(k.kind), k.node, static_cast<unsigned>(k.code),
                static_cast<unsigned>(k.error_register));
  if (k.kind == canopen::FaultKind::sdo_refused && index >= 0)  // (configure: not the real-time path)
    std::snprintf(b, sizeof b, "canopen: %s", master_.plan_error(index).c_str());
  if (!fault().active) set_fault(index, k.code, b);  // the first cause stays (a sensor's, a stop request)
  return false;
}

bool CanopenBackend::on_configure() {
  master_.configure(clock_.now_ns());
  last_write_ns_ = -1;
  while (master_.phase() == canopen::MasterPhase::configuring) {
    clock_.sleep_ns(100'000);
    master_.read(clock_.now_ns());
  }
  if (master_.phase() == canopen::MasterPhase::configured) return true;
  report_master_fault();
  stop_drives();  // not started: the NMT command of canopen.on_exit_nmt
  return false;
}

bool CanopenBackend::on_activate() {
  // After a stop sequence the drives no longer watch the master's heartbeat (0x1016:1 = 0):
  // the SDO configuration again (it writes 0x1016) before they are enabled.
  if (consumers_off_ && !on_configure()) return false;
  consumers_off_ = false;
  const auto period = static_cast<std::int64_t>(config_.canopen.sync_period_s * 1e9);
  const std::array<double, kMaxDrives> zero{};
  const std::span<const double> v(zero.data(), static_cast<std::size_t>(master_.drive_count()));
  master_.start(clock_.now_ns(), recovering_);
  recovering_ = false;
  std::int64_t next = clock_.now_ns();
  while (master_.phase() == canopen::MasterPhase::enabling) {
    master_.write(last_write_ns_ = clock_.now_ns(), v);
    clock_.sleep_until_ns(next = skip_missed_periods(next + period, clock_.now_ns(), period));
    master_.read(clock_.now_ns());
  }
  if (master_.phase() == canopen::MasterPhase::operational) return true;
  master_.write(last_write_ns_ = clock_.now_ns(), v);  // the fault's cycle: quick stop to every drive
  report_master_fault();
  stop_drives();
  return false;
}

bool CanopenBackend::on_deactivate() {
  return stop_drives();
}

bool CanopenBackend::on_recover() {
  stop_drives();  // then configure() and activate() reset the drives' faults
  recovering_ = true;
  return true;
}

bool CanopenBackend::on_read(std::int64_t now_ns) {
  master_.read(now_ns);
  return !master_.fault_latched() || report_master_fault();
}

bool CanopenBackend::on_write(std::int64_t now_ns, std::span<const double> velocity) {
  master_.write(now_ns, velocity);  // zero and quick stop while a fault is latched
  last_write_ns_ = now_ns;
  return !master_.fault_latched() || report_master_fault();
}

}  // namespace tasc::hal
