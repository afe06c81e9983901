// The `socketcan` backend: CiA 402 drives through the CANopen master, on any CanBus
// (SocketCanBus on a real interface, an in-memory bus in tests). configure() runs the
// SDO configuration, activate() starts the nodes and enables every drive; read()/write()
// are the master's cycle. The lifecycle waits use an injected clock.
#pragma once

#include <tasc/hal/canopen/master.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/hardware.hpp>

#include <memory>

namespace tasc::hal {

class CanopenBackend : public RobotHardware {
 public:
  /// The bus and the clock must outlive the backend.
  CanopenBackend(const HalConfig& config, canopen::CanBus& bus, Clock& clock);

  int drive_count() const override { return master_.drive_count(); }
  DriveFeedback drive(int i) const override;
  const canopen::CanopenMaster& master() const { return master_; }
  bool needs_monotonic_time() const override { return true; }

 protected:
  bool on_configure() override;
  bool on_activate() override;
  bool on_deactivate() override;
  bool on_recover() override;
  bool on_read(std::int64_t now_ns) override;
  bool on_write(std::int64_t now_ns, std::span<const double> velocity) override;
  void on_stop_request(std::int64_t now_ns) override { master_.quick_stop(now_ns); }

 private:
  bool report_master_fault();
  HalConfig config_;
  canopen::CanopenMaster master_;
  Clock& clock_;
  bool recovering_ = false;
};

/// The backend a configuration names, on its own SocketCanBus for `socketcan`.
std::unique_ptr<RobotHardware> make_hardware(const HalConfig& config);

}  // namespace tasc::hal
