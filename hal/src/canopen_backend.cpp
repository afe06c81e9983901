#include <tasc/hal/canopen_backend.hpp>
#include <tasc/hal/sim_backend.hpp>
#include <tasc/hal/socketcan_bus.hpp>

#include <cstdio>

#include <array>

namespace tasc::hal {

CanopenBackend::CanopenBackend(const HalConfig& config, canopen::CanBus& bus, Clock& clock)
    : config_(config), master_(config, bus), clock_(clock) {
  if (config.wheel_count() == 2) set_cart(config.cart);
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
  char b[160];
  std::snprintf(b, sizeof b, "canopen: %s, node %d, code 0x%04X, error register 0x%02X",
                canopen::to_string(k.kind), k.node, static_cast<unsigned>(k.code),
                static_cast<unsigned>(k.error_register));
  set_fault(index, k.code, b);
  return false;
}

bool CanopenBackend::on_configure() {
  master_.configure(clock_.now_ns());
  while (master_.phase() == canopen::MasterPhase::configuring) {
    clock_.sleep_ns(100'000);
    master_.read(clock_.now_ns());
  }
  return master_.phase() == canopen::MasterPhase::configured || report_master_fault();
}

bool CanopenBackend::on_activate() {
  const auto period = static_cast<std::int64_t>(config_.canopen.sync_period_s * 1e9);
  const std::array<double, kMaxDrives> zero{};
  const std::span<const double> v(zero.data(), static_cast<std::size_t>(master_.drive_count()));
  master_.start(clock_.now_ns(), recovering_);
  recovering_ = false;
  while (master_.phase() == canopen::MasterPhase::enabling) {
    master_.write(clock_.now_ns(), v);
    clock_.sleep_ns(period);
    master_.read(clock_.now_ns());
  }
  return master_.phase() == canopen::MasterPhase::operational || report_master_fault();
}

bool CanopenBackend::on_deactivate() {
  master_.stop(clock_.now_ns());
  return true;
}

bool CanopenBackend::on_recover() {
  master_.stop(clock_.now_ns());  // then configure() and activate() reset the drives' faults
  recovering_ = true;
  return true;
}

bool CanopenBackend::on_read(std::int64_t now_ns) {
  master_.read(now_ns);
  return !master_.fault_latched() || report_master_fault();
}

bool CanopenBackend::on_write(std::int64_t now_ns, std::span<const double> velocity) {
  master_.write(now_ns, velocity);  // zero and quick stop while a fault is latched
  return !master_.fault_latched() || report_master_fault();
}

std::unique_ptr<RobotHardware> make_hardware(const HalConfig& config) {
  if (config.backend == BackendKind::sim) return std::make_unique<SimBackend>(config);
  struct Owning : CanopenBackend {
    Owning(const HalConfig& c, std::unique_ptr<SocketCanBus> b, std::unique_ptr<MonotonicClock> k)
        : CanopenBackend(c, *b, *k), bus(std::move(b)), clock(std::move(k)) {}
    std::unique_ptr<SocketCanBus> bus;
    std::unique_ptr<MonotonicClock> clock;
  };
  auto bus = std::make_unique<SocketCanBus>(config.canopen.interface);
  auto clock = std::make_unique<MonotonicClock>();
  return std::make_unique<Owning>(config, std::move(bus), std::move(clock));
}

}  // namespace tasc::hal
