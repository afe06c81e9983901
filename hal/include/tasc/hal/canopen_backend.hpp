// The `socketcan` backend: CiA 402 drives through the CANopen master, on any CanBus
// (SocketCanBus on a real interface, an in-memory bus in tests). configure() runs the
// SDO configuration, activate() starts the nodes and enables every drive; read()/write()
// are the master's cycle. The lifecycle waits use an injected clock. Every way out --
// deactivate(), safe_stop() in any state, recover(), a failed configure()/activate(), the
// destructor -- runs the master's stop sequence (quick stop, disable voltage, heartbeat
// consumers off, canopen.on_exit_nmt) with SYNC and heartbeat going on the period's
// schedule, continuing from the last cycle's write. The configuration's CANopen sensor nodes
// (the master's) are sources of the backend from its construction on.
#pragma once

#include <tasc/hal/backend_factory.hpp>  // make_hardware(), declared here before it had a file of its own
#include <tasc/hal/canopen/master.hpp>
#include <tasc/hal/hal_config.hpp>
#include <tasc/hal/hardware.hpp>

#include <memory>

namespace tasc::hal {

class CanopenBackend : public RobotHardware {
 public:
  /// The bus and the clock must outlive the backend.
  CanopenBackend(const HalConfig& config, canopen::CanBus& bus, Clock& clock);
  ~CanopenBackend() override;

  int drive_count() const override { return master_.drive_count(); }
  DriveFeedback drive(int i) const override;
  const canopen::CanopenMaster& master() const { return master_; }
  bool needs_monotonic_time() const override { return true; }

 protected:
  bool on_configure() override;
  bool on_activate() override;
  bool on_deactivate() override;
  bool on_recover() override;
  bool on_safe_stop() override { return stop_drives(); }
  bool on_read(std::int64_t now_ns) override;
  bool on_write(std::int64_t now_ns, std::span<const double> velocity) override;
  void on_stop_request(std::int64_t now_ns) override { master_.quick_stop(now_ns); }

 private:
  bool report_master_fault();
  /// The stop sequence to its end; true if it ran (or had run) to the NMT command.
  bool stop_drives();
  std::int64_t period_ns() const { return static_cast<std::int64_t>(config_.canopen.sync_period_s * 1e9); }
  HalConfig config_;
  canopen::CanopenMaster master_;
  Clock& clock_;
  bool recovering_ = false;
  bool consumers_off_ = false;       // a stop sequence ran: configure again before enabling
  std::int64_t last_write_ns_ = -1;  // the last cycle's write (the schedule the stop sequence continues)
};

}  // namespace tasc::hal
