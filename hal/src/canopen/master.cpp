#include <tasc/hal/canopen/master.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tasc::hal::canopen {

const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::none: return "none";
    case FaultKind::drive_fault: return "drive fault";
    case FaultKind::emergency: return "emergency";
    case FaultKind::heartbeat_lost: return "heartbeat lost";
    case FaultKind::nmt_state: return "NMT state";
    case FaultKind::tpdo_missing: return "TPDO missing";
    case FaultKind::bus_off: return "bus off";
    case FaultKind::sdo_failed: return "SDO failed";
    case FaultKind::enable_timeout: return "enable timeout";
    case FaultKind::sdo_refused: return "SDO write refused by the device description";
    case FaultKind::invalid_command: return "invalid command";
    case FaultKind::stop_requested: return "stop requested";
  }
  return "?";
}

const char* to_string(MasterPhase p) {
  switch (p) {
    case MasterPhase::idle: return "idle";
    case MasterPhase::configuring: return "configuring";
    case MasterPhase::configured: return "configured";
    case MasterPhase::enabling: return "enabling";
    case MasterPhase::operational: return "operational";
    case MasterPhase::fault: return "fault";
  }
  return "?";
}

std::string Fault::describe() const {
  char b[160];
  std::snprintf(b, sizeof b, "%s, node %d, code 0x%04X, error register 0x%02X, at %.6f s", to_string(kind),
                node, static_cast<unsigned>(code), static_cast<unsigned>(error_register),
                static_cast<double>(detected_ns) * 1e-9);
  return b;
}

namespace {
constexpr std::int64_t ms(int v) {
  return static_cast<std::int64_t>(v) * 1'000'000;
}

}  // namespace

CanopenMaster::CanopenMaster(const HalConfig& config, CanBus& bus) : bus_config_(config.canopen), bus_(bus) {
  drives_.resize(config.drives.size());
  const auto layout = [](const PdoConfig& pc, PdoLayout& l) {
    l.cob_id = pc.cob_id;
    int at = 0;
    for (const auto& e : pc.mapping) {
      if (l.count >= kMaxPdoEntries) break;
      Slot s = Slot::other;
      if (e.subindex == 0) switch (e.index) {
          case 0x6040: s = Slot::controlword; break;
          case 0x60FF: s = Slot::target_velocity; break;
          case 0x607A: s = Slot::target_position; break;
          case 0x6071: s = Slot::target_torque; break;
          case 0x6041: s = Slot::statusword; break;
          case 0x6064: s = Slot::position; break;
          case 0x606C: s = Slot::velocity; break;
          case 0x6061: s = Slot::mode_display; break;
          case 0x6077: s = Slot::torque_actual; break;
          default: break;
        }
      const auto k = static_cast<std::size_t>(l.count++);
      l.slot[k] = s;
      l.at[k] = static_cast<std::uint8_t>(at);
      l.size[k] = static_cast<std::uint8_t>(e.bits / 8);
      l.has_statusword = l.has_statusword || s == Slot::statusword;
      at += e.bits / 8;
    }
    l.bytes = static_cast<std::uint8_t>(at);
  };
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    Drive& d = drives_[i];
    d.config = config.drives[i];
    by_node_[static_cast<std::size_t>(d.config.node_id)] = static_cast<int>(i) + 1;
    for (const auto& pc : rpdo_layout(d.config))
      if (pc.enabled && d.rpdo_count < kMaxPdos) layout(pc, d.rpdo[static_cast<std::size_t>(d.rpdo_count++)]);
    for (const auto& pc : tpdo_layout(d.config))
      if (pc.enabled && d.tpdo_count < kMaxPdos) {
        tpdo_of_[pc.cob_id & 0x7FF] =
            static_cast<std::int16_t>(i * kMaxPdos + static_cast<std::size_t>(d.tpdo_count) + 1);
        layout(pc, d.tpdo[static_cast<std::size_t>(d.tpdo_count++)]);
      }
    const auto plan = hal::sdo_plan(d.config, bus_config_);
    d.plan_error = check_sdo_plan(d.config, plan, nullptr);
    for (const auto& w : plan)
      d.plan.push_back({w.index, w.subindex, w.size,
                        static_cast<std::uint32_t>(static_cast<std::uint64_t>(w.value) &
                                                   (w.size >= 4 ? 0xFFFFFFFFu : (1u << (8 * w.size)) - 1))});
    d.plan_size = static_cast<int>(d.plan.size());
  }
  for (const auto& sc : config.sensors)
    if (sc.kind == SensorKind::canopen) sensors_.emplace_back(sc, config.canopen);
  for (std::size_t k = 0; k < sensors_.size(); ++k) {
    const auto mark = [&](std::uint32_t id) { sensor_of_[id & 0x7FF] = static_cast<std::int8_t>(k + 1); };
    const SensorConfig& sc = sensors_[k].config();
    for (const auto& v : sc.values) mark(v.cob_id);
    mark(0x80u + static_cast<std::uint32_t>(sc.node_id));
    mark(0x700u + static_cast<std::uint32_t>(sc.node_id));
  }
}

bool CanopenMaster::send(const CanFrame& f) {
  const bool ok = bus_.send(f);
  if (!ok) ++send_failures_;
  return ok;
}

void CanopenMaster::configure(std::int64_t now_ns) {
  started_ = false;
  stop_step_ = StopStep::none;
  for (const auto& d : drives_)
    if (!d.plan_error.empty()) {  // validated before anything is sent
      latch(FaultKind::sdo_refused, d.config.node_id, 0, 0, now_ns);
      return;
    }
  send(encode_nmt(NmtCommand::enter_pre_operational, 0));
  phase_ = MasterPhase::configuring;
  for (auto& s : sensors_) s.stop_supervision();
  for (auto& d : drives_) {
    d.plan_step = 0;
    d.sdo_attempts = 0;
    send_sdo(d, now_ns);
  }
}

void CanopenMaster::send_sdo(Drive& d, std::int64_t now_ns) {
  send_sdo(d, d.plan[static_cast<std::size_t>(d.plan_step)], now_ns);
}

void CanopenMaster::send_sdo(Drive& d, const SdoWrite& w, std::int64_t now_ns) {
  send(encode_sdo({SdoKind::download_request, static_cast<std::uint8_t>(d.config.node_id), w.index,
                   w.subindex, w.value, w.size},
                  false));
  d.sdo_waiting = true;
  d.sdo_sent_ns = now_ns;
  ++d.sdo_attempts;
}

void CanopenMaster::start(std::int64_t now_ns, bool reset_faults) {
  send(encode_nmt(NmtCommand::start, 0));
  started_ = true;
  started_ns_ = now_ns;
  next_master_heartbeat_ns_ = now_ns;  // the first write() sends it; then every period on
  stop_step_ = StopStep::none;
  phase_ = MasterPhase::enabling;
  for (auto& s : sensors_) s.start_supervision(now_ns);
  for (auto& d : drives_) {
    d.last_heartbeat_ns = now_ns;  // the first heartbeat is due within the consumer time
    d.syncs_without_tpdo = 0;
    d.feedback.state = Cia402State::unknown;
    d.resetting = reset_faults;
  }
}

void CanopenMaster::reset(std::int64_t now_ns) {
  if (phase_ != MasterPhase::fault || !started_) return;
  fault_ = Fault{};
  bus_off_ = false;
  send(encode_nmt(NmtCommand::start, 0));
  started_ns_ = now_ns;
  phase_ = MasterPhase::enabling;
  for (auto& s : sensors_) s.start_supervision(now_ns);
  for (auto& d : drives_) {
    d.last_heartbeat_ns = now_ns;
    d.syncs_without_tpdo = 0;
    d.resetting =
        d.feedback.state == Cia402State::fault || d.feedback.state == Cia402State::fault_reaction_active;
  }
}

const char* to_string(CanopenMaster::StopStep s) {
  switch (s) {
    case CanopenMaster::StopStep::none: return "none";
    case CanopenMaster::StopStep::quick_stop: return "quick stop to standstill";
    case CanopenMaster::StopStep::disable: return "disable voltage";
    case CanopenMaster::StopStep::consumer_off: return "heartbeat consumer off (SDO 0x1016:1)";
    case CanopenMaster::StopStep::done: return "done";
  }
  return "?";
}

void CanopenMaster::shutdown(std::int64_t now_ns) {
  if (stop_step_ != StopStep::none) return;  // under way or done
  stop_timeout_node_ = 0;
  stop_timeout_step_ = StopStep::none;
  if (!started_) {
    finish_stop();
    return;
  }
  enter_stop_step(StopStep::quick_stop, now_ns);
}

void CanopenMaster::enter_stop_step(StopStep s, std::int64_t now_ns) {
  stop_step_ = s;
  stop_step_ns_ = now_ns;
  stop_written_ns_ = -1;
  if (s != StopStep::consumer_off) return;
  constexpr SdoWrite off{0x1016, 1, 4, 0};  // CiA 301: consumer heartbeat time 0 = not monitored
  for (auto& d : drives_) {
    d.consumer_off = false;
    d.sdo_attempts = 0;
    send_sdo(d, off, now_ns);
  }
}

void CanopenMaster::finish_stop() {
  NmtCommand c = NmtCommand::enter_pre_operational;
  if (bus_config_.on_exit_nmt == ExitNmt::stopped) c = NmtCommand::stop;
  if (bus_config_.on_exit_nmt == ExitNmt::reset_communication) c = NmtCommand::reset_communication;
  send(encode_nmt(c, 0));
  stop_step_ = StopStep::done;
  started_ = false;
  for (auto& s : sensors_) s.stop_supervision();
  for (auto& d : drives_) d.sdo_waiting = false;
  if (phase_ != MasterPhase::fault) phase_ = MasterPhase::idle;
}

namespace {
/// Stopped under quick stop: "quick stop active" only says the drive is on its braking ramp
/// (CiA 402; with quick stop option codes 5..8 it stays there at standstill), so it counts
/// once the drive's velocity is at standstill (1 % of its limit); a drive that went on to
/// switch on disabled (option codes 1..3) or to fault has stopped.
bool quick_stopped(const CanopenMaster::DriveStopView& d) {
  if (d.state == Cia402State::quick_stop_active) return std::abs(d.velocity) <= 0.01 * d.max_velocity;
  return d.state == Cia402State::switch_on_disabled || d.state == Cia402State::not_ready_to_switch_on ||
         d.state == Cia402State::fault;
}
bool disabled(Cia402State s) {
  return s == Cia402State::switch_on_disabled || s == Cia402State::not_ready_to_switch_on ||
         s == Cia402State::fault;
}
}  // namespace

void CanopenMaster::progress_stop(std::int64_t now_ns) {
  const bool timed_out = now_ns - stop_step_ns_ > ms(bus_config_.stop_timeout_ms);
  bool all = stop_written_ns_ >= 0;  // a state reported after this step's first command
  switch (stop_step_) {
    case StopStep::quick_stop:
    case StopStep::disable:
      for (const auto& d : drives_) {
        const bool done = d.feedback.stamp_ns > stop_written_ns_ &&
                          (stop_step_ == StopStep::quick_stop
                               ? quick_stopped({d.feedback.state, d.feedback.velocity, d.config.max_velocity})
                               : disabled(d.feedback.state));
        if (!done && timed_out && stop_timeout_node_ == 0) {  // the first drive that did not follow
          stop_timeout_node_ = d.config.node_id;
          stop_timeout_step_ = stop_step_;
        }
        all = all && done;
      }
      if (!all && !timed_out) return;
      if (stop_step_ == StopStep::quick_stop)
        enter_stop_step(StopStep::disable, now_ns);
      else if (bus_config_.drive_consumer_ms != 0)
        enter_stop_step(StopStep::consumer_off, now_ns);
      else
        finish_stop();
      return;
    case StopStep::consumer_off:
      all = true;
      for (auto& d : drives_) {
        all = all && d.consumer_off;
        if (!d.consumer_off && d.sdo_waiting && now_ns - d.sdo_sent_ns > ms(bus_config_.sdo_timeout_ms) &&
            d.sdo_attempts <= bus_config_.sdo_retries)
          send_sdo(d, {0x1016, 1, 4, 0}, now_ns);
        if (!d.consumer_off && timed_out && stop_timeout_node_ == 0) {
          stop_timeout_node_ = d.config.node_id;
          stop_timeout_step_ = stop_step_;
        }
      }
      if (all || timed_out) finish_stop();
      return;
    case StopStep::none:
    case StopStep::done: return;
  }
}

void CanopenMaster::latch(FaultKind k, int node, std::uint32_t code, std::uint8_t reg, std::int64_t now_ns) {
  ++fault_count_;
  if (phase_ == MasterPhase::fault) return;  // keep the first cause
  fault_ = {k, node, code, reg, now_ns};
  phase_ = MasterPhase::fault;
}

void CanopenMaster::on_tpdo(Drive& d, const PdoLayout& p, const CanFrame& f, std::int64_t now_ns) {
  if (f.len < p.bytes) return;  // too short for its mapping: ignored (it counts as missing)
  for (std::size_t k = 0; k < p.count; ++k) {
    const std::uint32_t raw = get_le(f, p.at[k], p.size[k]);
    switch (p.slot[k]) {
      case Slot::statusword: d.feedback.statusword = static_cast<std::uint16_t>(raw); break;
      case Slot::position: {
        const auto pos = static_cast<std::int32_t>(raw);
        if (d.have_position)
          d.unwrapped += static_cast<std::int32_t>(raw - static_cast<std::uint32_t>(d.last_raw));
        else
          d.unwrapped = pos;
        d.have_position = true;
        d.last_raw = pos;
        d.feedback.position = static_cast<double>(d.unwrapped) / d.config.counts_per_rad();
        break;
      }
      case Slot::velocity:
        d.feedback.velocity = static_cast<double>(static_cast<std::int32_t>(raw)) / d.config.counts_per_rad();
        break;
      case Slot::mode_display: d.feedback.mode_display = static_cast<std::int8_t>(raw); break;
      case Slot::torque_actual: d.feedback.torque_actual = static_cast<std::int16_t>(raw); break;
      default: break;
    }
  }
  if (!p.has_statusword) return;
  // The TPDO with the statusword is the drive's supervised one (CiA 402 state, freshness).
  d.feedback.state = state_from_statusword(d.feedback.statusword);
  d.feedback.stamp_ns = now_ns;
  d.syncs_without_tpdo = 0;
  const bool faulted =
      d.feedback.state == Cia402State::fault || d.feedback.state == Cia402State::fault_reaction_active;
  if (!faulted) d.resetting = false;
  if (started_ && !d.resetting && faulted)
    latch(FaultKind::drive_fault, d.config.node_id, d.feedback.last_emcy_code, d.feedback.last_emcy_register,
          now_ns);
}

void CanopenMaster::dispatch(const CanFrame& f, std::int64_t now_ns) {
  if (const auto e = decode_error_frame(f)) {
    if (e->error_passive) error_passive_ = true;
    if (e->back_to_error_active || e->restarted) error_passive_ = false;
    if (e->bus_off) {
      bus_off_ = true;
      if (started_) latch(FaultKind::bus_off, 0, 0, 0, now_ns);
    }
    return;
  }
  if (f.rtr || f.len > 8) return;
  const std::uint32_t id = f.id & 0x7FF;
  if (const int s = sensor_of_[id]; s > 0) {
    sensors_[static_cast<std::size_t>(s - 1)].on_frame(f, now_ns);
    return;
  }
  if (const int t = tpdo_of_[id]; t > 0) {
    Drive& d = drives_[static_cast<std::size_t>((t - 1) / kMaxPdos)];
    on_tpdo(d, d.tpdo[static_cast<std::size_t>((t - 1) % kMaxPdos)], f, now_ns);
    return;
  }
  if (const auto h = decode_heartbeat(f)) {
    if (const int t = by_node_[h->node]; t > 0) {
      Drive& d = drives_[static_cast<std::size_t>(t - 1)];
      d.last_heartbeat_ns = now_ns;
      d.feedback.nmt = h->state;
      // A drive that rebooted or left operational on its own; heartbeats sent before the
      // start command was processed are forgiven for one consumer period.
      if (started_ && h->state != NmtState::operational &&
          (h->state == NmtState::boot_up || now_ns - started_ns_ > ms(bus_config_.heartbeat_consumer_ms)))
        latch(FaultKind::nmt_state, h->node, static_cast<std::uint32_t>(h->state), 0, now_ns);
    }
    return;
  }
  if (const auto e = decode_emcy(f)) {
    if (const int t = by_node_[e->node]; t > 0) {
      Drive& d = drives_[static_cast<std::size_t>(t - 1)];
      d.feedback.last_emcy_code = e->error_code;
      d.feedback.last_emcy_register = e->error_register;
      if (e->error_code != 0 && started_)
        latch(FaultKind::emergency, e->node, e->error_code, e->error_register, now_ns);
    }
    return;
  }
  if (const auto m = decode_sdo(f, true)) {
    if (const int t = by_node_[m->node]; t > 0 && stop_step_ == StopStep::consumer_off) {
      Drive& d = drives_[static_cast<std::size_t>(t - 1)];
      if (d.sdo_waiting && m->index == 0x1016 && m->subindex == 1 &&
          (m->kind == SdoKind::download_response || m->kind == SdoKind::abort)) {
        d.sdo_waiting = false;
        d.consumer_off = true;  // an abort: that drive does not let it be switched off; nothing more to do
      }
      return;
    }
    if (const int t = by_node_[m->node]; t > 0 && phase_ == MasterPhase::configuring) {
      Drive& d = drives_[static_cast<std::size_t>(t - 1)];
      const SdoWrite& w = d.plan[static_cast<std::size_t>(d.plan_step)];
      if (!d.sdo_waiting || m->index != w.index || m->subindex != w.subindex) return;
      if (m->kind == SdoKind::abort) {
        latch(FaultKind::sdo_failed, m->node, m->value, 0, now_ns);
        return;
      }
      if (m->kind != SdoKind::download_response) return;
      d.sdo_waiting = false;
      d.sdo_attempts = 0;
      if (++d.plan_step < d.plan_size) send_sdo(d, now_ns);
    }
  }
}

void CanopenMaster::progress_sdo(std::int64_t now_ns) {
  bool done = true;
  for (auto& d : drives_) {
    if (d.plan_step >= d.plan_size) continue;
    done = false;
    if (d.sdo_waiting && now_ns - d.sdo_sent_ns > ms(bus_config_.sdo_timeout_ms)) {
      if (d.sdo_attempts > bus_config_.sdo_retries) {
        latch(FaultKind::sdo_failed, d.config.node_id, kSdoAbortTimeout, 0, now_ns);
        return;
      }
      send_sdo(d, now_ns);
    }
  }
  if (done) phase_ = MasterPhase::configured;
}

void CanopenMaster::supervise(std::int64_t now_ns) {
  for (auto& s : sensors_) s.supervise(now_ns);
  for (auto& d : drives_) {
    if (now_ns - d.last_heartbeat_ns > ms(bus_config_.heartbeat_consumer_ms))
      latch(FaultKind::heartbeat_lost, d.config.node_id, 0, 0, now_ns);
    if (d.syncs_without_tpdo > bus_config_.max_missed_tpdo)
      latch(FaultKind::tpdo_missing, d.config.node_id, static_cast<std::uint32_t>(d.syncs_without_tpdo), 0,
            now_ns);
    d.feedback.valid = d.have_position && d.syncs_without_tpdo <= 1 && phase_ != MasterPhase::fault;
  }
  if (phase_ == MasterPhase::enabling) {
    bool all = true;
    for (const auto& d : drives_) all = all && d.feedback.state == Cia402State::operation_enabled;
    if (all)
      phase_ = MasterPhase::operational;
    else if (now_ns - started_ns_ > ms(bus_config_.enable_timeout_ms)) {
      for (const auto& d : drives_)
        if (d.feedback.state != Cia402State::operation_enabled) {
          latch(FaultKind::enable_timeout, d.config.node_id, static_cast<std::uint32_t>(d.feedback.state), 0,
                now_ns);
          break;
        }
    }
  }
  for (auto& d : drives_)  // valid again once the phase is known
    d.feedback.valid = d.have_position && d.syncs_without_tpdo <= 1 && phase_ != MasterPhase::fault;
}

void CanopenMaster::read(std::int64_t now_ns) {
  CanFrame f;
  while (bus_.receive(f)) dispatch(f, now_ns);
  if (phase_ == MasterPhase::configuring) progress_sdo(now_ns);
  if (started_) supervise(now_ns);
  if (stopping()) progress_stop(now_ns);
}

std::int32_t CanopenMaster::to_counts_per_s(int i, double v) const {
  const DriveConfig& c = drives_[static_cast<std::size_t>(i)].config;
  if (!std::isfinite(v)) return 0;
  if (v > c.max_velocity) v = c.max_velocity;
  if (v < -c.max_velocity) v = -c.max_velocity;
  const double counts = std::round(v * c.counts_per_rad());
  constexpr double lim = std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(counts > lim ? lim : counts < -lim ? -lim : counts);
}

std::int16_t CanopenMaster::to_target_torque(int i, double v, double measured) const {
  const DriveConfig& c = drives_[static_cast<std::size_t>(i)].config;
  if (!std::isfinite(v) || !std::isfinite(measured) || c.rated_torque <= 0) return 0;
  v = std::clamp(v, -c.max_velocity, c.max_velocity);
  const double torque = std::clamp(c.torque_gain * (v - measured), -c.max_torque, c.max_torque);
  return static_cast<std::int16_t>(std::clamp(std::round(1000 * torque / c.rated_torque), -32767.0, 32767.0));
}

void CanopenMaster::write(std::int64_t now_ns, std::span<const double> velocity) {
  if (!started_) return;
  for (std::size_t i = 0; i < velocity.size() && i < drives_.size(); ++i)
    if (!std::isfinite(velocity[i]))
      latch(FaultKind::invalid_command, drives_[i].config.node_id, 0, 0, now_ns);
  reset_edge_ = !reset_edge_;
  const bool moving = phase_ == MasterPhase::operational && stop_step_ == StopStep::none;
  for (std::size_t i = 0; i < drives_.size(); ++i) {
    Drive& d = drives_[i];
    std::uint16_t cw = kCwQuickStop;
    std::int32_t target = 0;
    if (stop_step_ == StopStep::disable || stop_step_ == StopStep::consumer_off) {
      cw = kCwDisableVoltage;
    } else if (phase_ != MasterPhase::fault && stop_step_ == StopStep::none) {
      cw = controlword_towards_enabled(d.feedback.state, true, reset_edge_);
      if (moving && d.feedback.state == Cia402State::operation_enabled && i < velocity.size())
        target = to_counts_per_s(static_cast<int>(i), velocity[i]);
    }
    d.controlword = cw;
    // Position mode: the target integrates the velocity command over each SYNC period from
    // where the drive is when it starts to move. Not moving, it is the actual position (a
    // drive that is enabled stays where it is), except under quick stop / disable voltage,
    // where the drive ignores it and it stays the last one sent (no step in the record).
    const bool run = moving && d.feedback.state == Cia402State::operation_enabled && i < velocity.size();
    if (d.config.mode == DriveMode::position) {
      if (!run) {
        if (cw != kCwQuickStop && cw != kCwDisableVoltage) d.target_counts = static_cast<double>(d.unwrapped);
        d.target_set = false;
      } else {
        if (!d.target_set) d.target_counts = static_cast<double>(d.unwrapped);
        d.target_set = true;
        d.target_counts += static_cast<double>(target) * bus_config_.sync_period_s;
      }
    }
    for (std::size_t k = 0; k < static_cast<std::size_t>(d.rpdo_count); ++k) {
      const PdoLayout& p = d.rpdo[k];
      CanFrame f;
      f.id = p.cob_id;
      f.len = p.bytes;
      for (std::size_t e = 0; e < p.count; ++e) {
        std::uint32_t v = 0;
        switch (p.slot[e]) {
          case Slot::controlword: v = cw; break;
          case Slot::target_velocity: v = static_cast<std::uint32_t>(target); break;
          case Slot::target_position:
            v = static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(d.target_counts)));
            break;
          case Slot::target_torque:
            v = static_cast<std::uint16_t>(
                run && i < velocity.size()
                    ? to_target_torque(static_cast<int>(i), velocity[i], d.feedback.velocity)
                    : 0);
            break;
          default: break;
        }
        put_le(f, p.at[e], p.size[e], v);
      }
      send(f);
    }
    ++d.syncs_without_tpdo;
  }
  if (stopping() && stop_written_ns_ < 0) stop_written_ns_ = now_ns;
  send(encode_sync(bus_config_.sync_cob_id));
  // The heartbeat on its own absolute schedule, sent by the write nearest to each due time
  // (a multiple of the SYNC period: hal_config); a late cycle does not delay the next one.
  const std::int64_t hb = ms(bus_config_.master_heartbeat_ms);
  const auto half_cycle = static_cast<std::int64_t>(bus_config_.sync_period_s * 0.5e9);
  if (hb > 0 && now_ns + half_cycle >= next_master_heartbeat_ns_) {
    send(encode_heartbeat(static_cast<std::uint8_t>(bus_config_.master_node_id), NmtState::operational));
    next_master_heartbeat_ns_ += hb;
    if (next_master_heartbeat_ns_ + half_cycle <= now_ns) next_master_heartbeat_ns_ = now_ns + hb;  // skipped
  }
}

}  // namespace tasc::hal::canopen
