// A recorder of the frames a master sends and receives, and the checks the
// hardware-in-the-loop run makes on the record: NMT start before any PDO, the SYNC
// period, each drive's controlword sequence before motion, no motion before operation
// enabled, and the fault reaction (quick stop / zero within a deadline, nothing else until
// the reset). Recording never allocates (capacity fixed up front); the checks are pure.
#pragma once

#include <tasc/hal/canopen/can_bus.hpp>
#include <tasc/hal/canopen/protocol.hpp>
#include <tasc/hal/hal_config.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace tasc::hal::canopen {

struct RecordedFrame {
  std::int64_t t_ns;
  CanFrame frame;
  bool from_master;
};

class FrameRecorder {
 public:
  explicit FrameRecorder(std::size_t capacity) { frames_.reserve(capacity); }
  void record(std::int64_t t_ns, const CanFrame& f, bool from_master) {
    if (frames_.size() < frames_.capacity())
      frames_.push_back({t_ns, f, from_master});
    else
      ++dropped_;
  }
  const std::vector<RecordedFrame>& frames() const { return frames_; }
  std::size_t dropped() const { return dropped_; }
  void clear() { frames_.clear(), dropped_ = 0; }

 private:
  std::vector<RecordedFrame> frames_;
  std::size_t dropped_ = 0;
};

/// A drive's RPDO with the controlword and its TPDO with the statusword, read with the drive's
/// PDO layout (hal_config.hpp: rpdo_layout, tpdo_layout) whatever its mode. The target is
/// given as the motion it commands: the target velocity (velocity mode), the target torque
/// (torque mode), the change of the target position from the drive's previous RPDO
/// (position mode; 0 for the first): 0 means "no motion". Stateful (position mode): one
/// reader per pass over a record.
class DrivePdoReader {
 public:
  explicit DrivePdoReader(const HalConfig& c);
  /// The drive whose controlword RPDO this is, or -1.
  int drive_of_rpdo(const CanFrame& f) const;
  int drive_of_tpdo(const CanFrame& f) const;
  std::optional<Rpdo1> rpdo(int drive, const CanFrame& f);
  std::optional<std::uint16_t> statusword(int drive, const CanFrame& f) const;

 private:
  struct Field {
    int at = -1, size = 0;
  };
  struct Drive {
    std::uint32_t rpdo_cob = 0, tpdo_cob = 0;
    int rpdo_len = 0, tpdo_len = 0;
    Field cw, target, sw;
    DriveMode mode = DriveMode::velocity;
    std::int64_t last_position = 0;
    bool have_position = false;
  };
  std::vector<Drive> drives_;
};

/// A CanBus that records everything passing through another one, stamped with the time
/// last given to set_time().
class RecordingBus : public CanBus {
 public:
  RecordingBus(CanBus& inner, FrameRecorder& r) : inner_(inner), recorder_(r) {}
  void set_time(std::int64_t t_ns) { now_ = t_ns; }
  bool send(const CanFrame& f) override {
    recorder_.record(now_, f, true);
    return inner_.send(f);
  }
  bool receive(CanFrame& f) override {
    if (!inner_.receive(f)) return false;
    recorder_.record(now_, f, false);
    return true;
  }

 private:
  CanBus& inner_;
  FrameRecorder& recorder_;
  std::int64_t now_ = 0;
};

struct CheckResult {
  std::string name;
  bool ok = false;
  std::string detail;
};

/// No RPDO from the master before its first NMT start.
CheckResult check_nmt_start_before_pdo(const std::vector<RecordedFrame>& r, const HalConfig& c);
/// Every SYNC interval within tolerance * period of the period, except at most
/// max_outlier_fraction of them; the mean within 5 %.
CheckResult check_sync_period(const std::vector<RecordedFrame>& r, const HalConfig& c, double tolerance,
                              double max_outlier_fraction);
/// Per drive: controlwords 0x06, 0x07, 0x0F in this order before the first non-zero
/// target velocity, and no non-zero target before the drive reported operation enabled.
std::vector<CheckResult> check_enable_sequences(const std::vector<RecordedFrame>& r, const HalConfig& c);
/// After t_inject: within deadline_ns every drive gets quick stop / zero velocity, and
/// until t_until nothing but zero velocity with a non-enabling controlword follows.
CheckResult check_fault_reaction(const std::vector<RecordedFrame>& r, const HalConfig& c,
                                 const std::string& name, std::int64_t t_inject, std::int64_t deadline_ns,
                                 std::int64_t t_until);

/// The master's heartbeat (0x700 + master_node_id): the median interval within
/// tolerance (fraction) of canopen.master_heartbeat_ms.
CheckResult check_master_heartbeat_period(const std::vector<RecordedFrame>& r, const HalConfig& c,
                                          double tolerance);
/// The longest interval between two SYNCs of the master that ends in [from_ns, to_ns], at
/// most max_gap_ns (the handovers: enable -> start move -> real-time loop -> stop sequence).
CheckResult check_max_sync_gap(const std::vector<RecordedFrame>& r, const HalConfig& c,
                               std::int64_t max_gap_ns, std::int64_t from_ns = 0,
                               std::int64_t to_ns = std::numeric_limits<std::int64_t>::max(),
                               const std::string& name = "largest SYNC gap");
/// The stop sequence after a fault at t_fault: quick stop with zero to every drive within
/// deadline_ns, then nothing but zero / not enabling, disable voltage (0x00) to every drive,
/// then the NMT command of canopen.on_exit_nmt, after which the master sends no RPDO or
/// SYNC, and no drive raised EMCY 0x8130 (heartbeat lost) after the fault.
CheckResult check_stop_sequence(const std::vector<RecordedFrame>& r, const HalConfig& c,
                                const std::string& name, std::int64_t t_fault, std::int64_t deadline_ns);

}  // namespace tasc::hal::canopen
