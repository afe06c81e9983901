// The CANopen master for CiA 402 drives in cyclic synchronous velocity, position or torque
// mode: SDO configuration at start-up (checked against each drive's EDS/DCF first, the PDO
// mapping of the configuration), NMT, SYNC at the control rate, RPDO commands, TPDO
// feedback by each drive's PDO layout, heartbeat consumer, EMCY decoding and the fault reaction. A pure
// function of the frames it receives and the time it is given: no clock, no socket, no thread; everything is
// allocated in the constructor, read() and write() never allocate, lock or block.
//
// Fault reaction: a drive fault (statusword or EMCY), a missed heartbeat, a NMT state
// change of a drive, bus-off, a missing TPDO1 for more than max_missed_tpdo SYNC periods
// or a non-finite command latches a fault in read() (or write(), for a command); the
// same cycle's write() and every one after it send quick stop (controlword 0x02) with
// zero velocity to every drive until reset() is called explicitly.
//
// Stop sequence (shutdown()): whatever the phase, the master keeps its cycle going (SYNC,
// its heartbeat, one RPDO per drive every write()) while it quick-stops every drive (0x02)
// until each is at standstill (quick stop active at under 1 % of its velocity limit, or
// switch on disabled / fault: quick stop active alone means "braking"), then disables the
// voltage (0x00) until each reports switch on disabled / fault, then switches off every
// drive's consumer of the master heartbeat (SDO 0x1016:1 = 0, so that no drive raises EMCY
// 0x8130 when the master goes quiet), then sends the NMT command canopen.on_exit_nmt and
// goes quiet. Each step ends after canopen.stop_timeout_ms at the latest (a drive that does
// not answer does not hold the others up; the timeout must exceed the drives' quick-stop
// ramp); a step that ended by its timeout is reported (stop_timeout_node()), and the
// backend's stop then fails with a fault naming the step and the node.
//
// Sensor nodes (config.sensors of kind canopen): the master routes their TPDOs, heartbeats
// and EMCYs to them in read(), starts their supervision with the drives' NMT start (the
// broadcast) and runs their heartbeat consumers with the drives'. Their reaction is theirs
// (SensorNode: invalid values, or a fault the hardware turns into quick stop).
//
// The master heartbeat goes out with the SYNC, on its own absolute schedule (due times
// start + k * master_heartbeat_ms, sent by the write() nearest to each: the configuration
// requires a multiple of the SYNC period).
#pragma once

#include <tasc/hal/canopen/can_bus.hpp>
#include <tasc/hal/canopen/cia402.hpp>
#include <tasc/hal/canopen/protocol.hpp>
#include <tasc/hal/canopen/sensor_node.hpp>
#include <tasc/hal/hal_config.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace tasc::hal::canopen {

enum class FaultKind : std::uint8_t {
  none,
  drive_fault,      // statusword shows fault / fault reaction active; code = last EMCY code
  emergency,        // an EMCY with a non-zero error code
  heartbeat_lost,   // no heartbeat within heartbeat_consumer_ms
  nmt_state,        // a heartbeat that is not "operational" (code = the NMT state)
  tpdo_missing,     // no TPDO1 for more than max_missed_tpdo SYNC periods
  bus_off,          // the controller went bus-off (node 0)
  sdo_failed,       // configuration: an abort (code = abort code low 16 bits) or a timeout
  enable_timeout,   // a drive did not reach operation enabled in time
  sdo_refused,      // configuration: the drive's EDS/DCF forbids a write of the plan (none was sent)
  invalid_command,  // a non-finite velocity command (it was replaced by zero)
  stop_requested,   // quick_stop(): the application asked (e.g. its watchdog)
};
const char* to_string(FaultKind k);

struct Fault {
  FaultKind kind = FaultKind::none;
  int node = 0;            // 0: the bus or the master
  std::uint32_t code = 0;  // EMCY error code, SDO abort code, NMT state
  std::uint8_t error_register = 0;
  std::int64_t detected_ns = 0;
  std::string describe() const;  // not for the real-time path
};

enum class MasterPhase : std::uint8_t { idle, configuring, configured, enabling, operational, fault };
const char* to_string(MasterPhase p);

struct DriveFeedback {
  double position = 0;  // rad at the output
  double velocity = 0;  // rad/s
  Cia402State state = Cia402State::unknown;
  std::uint16_t statusword = 0;
  std::int8_t mode_display = 0;
  NmtState nmt = NmtState::boot_up;
  bool valid = false;  // fresh TPDO1 and no fault
  std::int64_t stamp_ns = 0;
  std::uint16_t last_emcy_code = 0;
  std::uint8_t last_emcy_register = 0;
  std::int16_t torque_actual = 0;  // 0x6077 if mapped, 1/1000 of the rated torque
};

class CanopenMaster {
 public:
  struct SdoWrite {
    std::uint16_t index;
    std::uint8_t subindex;
    std::uint8_t size;
    std::uint32_t value;
  };

  CanopenMaster(const HalConfig& config, CanBus& bus);

  /// Start-up: every drive to pre-operational, then the SDO configuration (sdo_plan(): the
  /// DCF's values, the sdo list, the mode, the PDO mapping, heartbeats), each write checked
  /// against the drive's EDS/DCF first. Progresses in read(); phase() becomes configured, or
  /// fault (sdo_failed; sdo_refused, with plan_error(), before anything is sent).
  void configure(std::int64_t now_ns);
  /// NMT start; SYNC starts with the next write() and the drives are enabled
  /// (0x06 -> 0x07 -> 0x0F). phase() becomes operational when all are enabled.
  /// reset_faults: drives still in fault get a fault reset (0x80) instead of a fault latch.
  void start(std::int64_t now_ns, bool reset_faults = false);
  /// Leaves the fault state explicitly: fault reset (0x80) to faulted drives, NMT start,
  /// supervision re-armed, then enabling again. Does nothing unless phase() is fault
  /// after start().
  void reset(std::int64_t now_ns);
  /// The application's stop: latches a fault (stop_requested), so this cycle's write() and
  /// every one after it send quick stop with zero velocity until reset(). Real-time safe.
  void quick_stop(std::int64_t now_ns) { latch(FaultKind::stop_requested, 0, 0, 0, now_ns); }
  /// Begins the stop sequence (above); read()/write() run it, stopping() is true until the
  /// NMT command went out. A fault latched before or during it stays latched (fault()).
  /// Without start() (configuration only) only the NMT command is sent.
  void shutdown(std::int64_t now_ns);
  bool stopping() const { return stop_step_ != StopStep::none && stop_step_ != StopStep::done; }
  /// The stop sequence has run to its end (until the next configure()).
  bool stopped() const { return stop_step_ == StopStep::done; }
  enum class StopStep : std::uint8_t { none, quick_stop, disable, consumer_off, done };
  /// The step of the last stop sequence that ended by its timeout (canopen.stop_timeout_ms)
  /// and the first node that did not follow it; node 0: every step completed.
  int stop_timeout_node() const { return stop_timeout_node_; }
  StopStep stop_timeout_step() const { return stop_timeout_step_; }
  /// What the stop sequence needs of a drive to call it stopped (quick stop: standstill).
  struct DriveStopView {
    Cia402State state;
    double velocity, max_velocity;  // rad/s
  };

  /// The cycle, first half: every received frame, then supervision (may latch a fault).
  void read(std::int64_t now_ns);
  /// The cycle, second half: one RPDO1 per drive (velocities in rad/s, joints then
  /// wheels; zero and quick stop while a fault is latched), then SYNC, and the master
  /// heartbeat when due.
  void write(std::int64_t now_ns, std::span<const double> velocity);

  MasterPhase phase() const { return phase_; }
  bool fault_latched() const { return phase_ == MasterPhase::fault; }
  const Fault& fault() const { return fault_; }  // the first fault since the last reset
  int fault_count() const { return fault_count_; }
  int drive_count() const { return static_cast<int>(drives_.size()); }
  const DriveFeedback& drive(int i) const { return drives_[static_cast<std::size_t>(i)].feedback; }
  std::uint16_t last_controlword(int i) const { return drives_[static_cast<std::size_t>(i)].controlword; }
  bool error_passive() const { return error_passive_; }
  int send_failures() const { return send_failures_; }
  const std::vector<SdoWrite>& sdo_plan(int i) const { return drives_[static_cast<std::size_t>(i)].plan; }
  /// Why a drive's plan is refused by its description ("" if it is not).
  const std::string& plan_error(int i) const { return drives_[static_cast<std::size_t>(i)].plan_error; }

  std::int32_t to_counts_per_s(int i, double rad_per_s) const;
  /// The torque-mode command: 0x6071 in 1/1000 of the rated torque for the velocity command v
  /// and the measured velocity (torque_gain * (v - measured), limited to max_torque).
  std::int16_t to_target_torque(int i, double v, double measured) const;

  static constexpr int kMaxPdos = 4, kMaxPdoEntries = 8;

  int sensor_count() const { return static_cast<int>(sensors_.size()); }
  SensorNode& sensor(int k) { return sensors_[static_cast<std::size_t>(k)]; }
  const SensorNode& sensor(int k) const { return sensors_[static_cast<std::size_t>(k)]; }

 private:
  /// What an entry of a PDO carries for the master.
  enum class Slot : std::uint8_t {
    other,  // written as 0 / ignored
    controlword,
    target_velocity,
    target_position,
    target_torque,
    statusword,
    position,
    velocity,
    mode_display,
    torque_actual
  };
  struct PdoLayout {
    std::uint32_t cob_id = 0;
    std::uint8_t bytes = 0, count = 0;
    bool has_statusword = false;
    std::array<std::uint8_t, kMaxPdoEntries> at{}, size{};  // byte offset and length of each entry
    std::array<Slot, kMaxPdoEntries> slot{};
  };
  struct Drive {
    DriveConfig config;
    DriveFeedback feedback;
    std::vector<SdoWrite> plan;
    std::string plan_error;
    int plan_size = 0, plan_step = 0, sdo_attempts = 0;
    std::array<PdoLayout, kMaxPdos> rpdo{}, tpdo{};
    int rpdo_count = 0, tpdo_count = 0;
    double target_counts = 0;  // position mode: the integrated target (unwrapped counts)
    bool target_set = false;
    std::int64_t sdo_sent_ns = 0;
    bool sdo_waiting = false;
    std::int64_t last_heartbeat_ns = 0;
    std::int64_t unwrapped = 0;  // position counts, int32 wrap-around removed
    std::int32_t last_raw = 0;
    bool have_position = false;
    int syncs_without_tpdo = 0;
    std::uint16_t controlword = 0;
    bool resetting = false;     // in fault at reset(): its fault statusword is expected until it leaves
    bool consumer_off = false;  // the stop sequence's SDO 0x1016:1 = 0 was answered
  };
  void dispatch(const CanFrame& f, std::int64_t now_ns);
  void on_tpdo(Drive& d, const PdoLayout& p, const CanFrame& f, std::int64_t now_ns);
  void supervise(std::int64_t now_ns);
  void progress_sdo(std::int64_t now_ns);
  void send_sdo(Drive& d, std::int64_t now_ns);
  void send_sdo(Drive& d, const SdoWrite& w, std::int64_t now_ns);
  void progress_stop(std::int64_t now_ns);
  void enter_stop_step(StopStep s, std::int64_t now_ns);
  void finish_stop();
  void latch(FaultKind k, int node, std::uint32_t code, std::uint8_t reg, std::int64_t now_ns);
  bool send(const CanFrame& f);

  CanopenConfig bus_config_;
  CanBus& bus_;
  std::vector<Drive> drives_;
  std::array<int, 128> by_node_{};             // node id -> drive index + 1
  std::array<std::int16_t, 0x800> tpdo_of_{};  // COB-ID -> drive index * kMaxPdos + TPDO + 1
  std::vector<SensorNode> sensors_;
  std::array<std::int8_t, 0x800> sensor_of_{};  // COB-ID (TPDO, EMCY, heartbeat) -> sensor index + 1
  MasterPhase phase_ = MasterPhase::idle;
  Fault fault_;
  int fault_count_ = 0;
  std::int64_t started_ns_ = 0, next_master_heartbeat_ns_ = 0;
  StopStep stop_step_ = StopStep::none;
  int stop_timeout_node_ = 0;
  StopStep stop_timeout_step_ = StopStep::none;
  std::int64_t stop_step_ns_ = 0;      // when the current step began
  std::int64_t stop_written_ns_ = -1;  // the first write() of the current step (-1: none yet)
  bool started_ = false, error_passive_ = false, bus_off_ = false;
  bool reset_edge_ = false;
  int send_failures_ = 0;
};

const char* to_string(CanopenMaster::StopStep s);

}  // namespace tasc::hal::canopen
