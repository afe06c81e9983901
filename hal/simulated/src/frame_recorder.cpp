#include <tasc/hal/canopen/cia402.hpp>
#include <tasc/hal/canopen/frame_recorder.hpp>
#include <tasc/hal/canopen/protocol.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tasc::hal::canopen {

DrivePdoReader::DrivePdoReader(const HalConfig& c) {
  const auto find = [](const std::vector<PdoConfig>& ps, std::uint16_t index, std::uint16_t index2,
                       std::uint32_t& cob, int& len, Field& a, Field* b) {
    for (const auto& p : ps) {
      if (!p.enabled) continue;
      int at = 0;
      bool here = false;
      Field fa, fb;
      for (const auto& e : p.mapping) {
        if (e.index == index && e.subindex == 0) fa = {at, e.bits / 8}, here = true;
        if (e.index == index2 && e.subindex == 0) fb = {at, e.bits / 8};
        at += e.bits / 8;
      }
      if (!here) continue;
      cob = p.cob_id, len = at, a = fa;
      if (b) *b = fb;
      return;
    }
  };
  for (const auto& d : c.drives) {
    Drive x;
    x.mode = d.mode;
    const std::uint16_t target = d.mode == DriveMode::velocity   ? 0x60FF
                                 : d.mode == DriveMode::position ? 0x607A
                                                                 : 0x6071;
    find(rpdo_layout(d), 0x6040, target, x.rpdo_cob, x.rpdo_len, x.cw, &x.target);
    find(tpdo_layout(d), 0x6041, 0, x.tpdo_cob, x.tpdo_len, x.sw, nullptr);
    drives_.push_back(x);
  }
}

int DrivePdoReader::drive_of_rpdo(const CanFrame& f) const {
  for (std::size_t i = 0; i < drives_.size(); ++i)
    if (!f.error && !f.rtr && f.id == drives_[i].rpdo_cob) return static_cast<int>(i);
  return -1;
}

int DrivePdoReader::drive_of_tpdo(const CanFrame& f) const {
  for (std::size_t i = 0; i < drives_.size(); ++i)
    if (!f.error && !f.rtr && f.id == drives_[i].tpdo_cob) return static_cast<int>(i);
  return -1;
}

std::optional<Rpdo1> DrivePdoReader::rpdo(int drive, const CanFrame& f) {
  Drive& d = drives_[static_cast<std::size_t>(drive)];
  if (f.error || f.id != d.rpdo_cob || f.len != d.rpdo_len || d.cw.at < 0) return std::nullopt;
  Rpdo1 r{static_cast<std::uint16_t>(get_le(f, d.cw.at, d.cw.size)), 0};
  if (d.target.at < 0) return r;
  const std::uint32_t raw = get_le(f, d.target.at, d.target.size);
  switch (d.mode) {
    case DriveMode::velocity: r.target_velocity = static_cast<std::int32_t>(raw); break;
    case DriveMode::torque: r.target_velocity = static_cast<std::int16_t>(raw); break;
    case DriveMode::position: {
      const auto pos = static_cast<std::int32_t>(raw);
      r.target_velocity =
          d.have_position ? static_cast<std::int32_t>(raw - static_cast<std::uint32_t>(d.last_position)) : 0;
      d.last_position = pos;
      d.have_position = true;
      break;
    }
  }
  return r;
}

std::optional<std::uint16_t> DrivePdoReader::statusword(int drive, const CanFrame& f) const {
  const Drive& d = drives_[static_cast<std::size_t>(drive)];
  if (f.error || f.id != d.tpdo_cob || f.len < d.tpdo_len || d.sw.at < 0) return std::nullopt;
  return static_cast<std::uint16_t>(get_le(f, d.sw.at, d.sw.size));
}

namespace {
std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char s[200];
  std::snprintf(s, sizeof s, f, a, b, c);
  return s;
}
int drive_of_rpdo(const HalConfig& c, const CanFrame& f) {
  for (std::size_t i = 0; i < c.drives.size(); ++i)
    if (!f.error && f.id == c.drives[i].rpdo1_cob_id) return static_cast<int>(i);
  return -1;
}
bool enabling(std::uint16_t cw) {
  return (cw & 0x8F) == 0x0F;
}
}  // namespace

CheckResult check_nmt_start_before_pdo(const std::vector<RecordedFrame>& r, const HalConfig& c) {
  CheckResult res{"nmt start before any PDO", false, ""};
  bool started = false;
  int pdos = 0;
  for (const auto& x : r) {
    if (!x.from_master) continue;
    if (const auto n = decode_nmt(x.frame); n && n->command == NmtCommand::start) started = true;
    if (drive_of_rpdo(c, x.frame) >= 0) {
      ++pdos;
      if (!started) {
        res.detail =
            fmt("RPDO 0x%03X at %.6f s before any NMT start", x.frame.id, static_cast<double>(x.t_ns) * 1e-9);
        return res;
      }
    }
  }
  res.ok = started && pdos > 0;
  res.detail = started ? fmt("%.0f RPDOs, all after NMT start", pdos) : "no NMT start recorded";
  if (started && pdos == 0) res.detail = "no RPDO recorded";
  return res;
}

CheckResult check_sync_period(const std::vector<RecordedFrame>& r, const HalConfig& c, double tolerance,
                              double max_outlier_fraction) {
  CheckResult res{"sync period", false, ""};
  const double period = c.canopen.sync_period_s;
  std::int64_t last = -1;
  std::vector<double> dts;
  dts.reserve(r.size());
  int outliers = 0, long_gaps = 0;
  double sum = 0, worst = 0;
  for (const auto& x : r) {
    if (!x.from_master || !is_sync(x.frame, c.canopen.sync_cob_id)) continue;
    if (last >= 0) {
      const double dt = static_cast<double>(x.t_ns - last) * 1e-9;
      sum += dt;
      dts.push_back(dt);
      worst = std::max(worst, std::abs(dt - period));
      if (std::abs(dt - period) > tolerance * period) ++outliers;
      if (dt > 1.5 * period) ++long_gaps;
    }
    last = x.t_ns;
  }
  const int n = static_cast<int>(dts.size());
  if (n < 10) {
    res.detail = fmt("only %.0f SYNC intervals recorded", n);
    return res;
  }
  // The median is the producer's period; the mean also counts the periods a starved
  // scheduler skipped (reported, not judged: that is the machine, not the protocol).
  std::nth_element(dts.begin(), dts.begin() + n / 2, dts.end());
  const double median = dts[static_cast<std::size_t>(n / 2)];
  res.ok = std::abs(median - period) <= 0.05 * period && outliers <= max_outlier_fraction * n;
  res.detail = fmt("median %.3f ms, ", median * 1e3) + fmt("mean %.3f ms, ", sum / n * 1e3) +
               fmt("worst deviation %.3f ms, ", worst * 1e3) + fmt("%.0f of ", outliers) +
               fmt("%.0f intervals outside ", n) + fmt("+-%.0f %% ", tolerance * 100) +
               fmt("(allowed %.0f %%), ", max_outlier_fraction * 100) +
               fmt("%.0f longer than 1.5 periods (skipped cycles)", long_gaps);
  return res;
}

std::vector<CheckResult> check_enable_sequences(const std::vector<RecordedFrame>& r, const HalConfig& c) {
  std::vector<CheckResult> out;
  for (std::size_t i = 0; i < c.drives.size(); ++i) {
    const auto& d = c.drives[i];
    CheckResult seq{"controlword sequence " + d.name, false, ""};
    CheckResult motion{"no motion before operation enabled " + d.name, true,
                       "no motion command before enabled"};
    const std::uint16_t want[3] = {kCwShutdown, kCwSwitchOn, kCwEnableOperation};
    DrivePdoReader reader(c);
    int got = 0;
    bool enabled = false, moved = false;
    for (const auto& x : r) {
      if (!x.from_master && reader.drive_of_tpdo(x.frame) == static_cast<int>(i))
        if (const auto sw = reader.statusword(static_cast<int>(i), x.frame))
          enabled = state_from_statusword(*sw) == Cia402State::operation_enabled;
      if (!x.from_master || reader.drive_of_rpdo(x.frame) != static_cast<int>(i)) continue;
      const auto p = reader.rpdo(static_cast<int>(i), x.frame);
      if (!p) continue;
      if (!moved && got < 3 && p->controlword == want[got]) ++got;
      if (p->target_velocity != 0 && !moved) {
        moved = true;
        if (motion.ok && !enabled) {
          motion.ok = false;
          motion.detail = fmt("target %.0f at %.6f s before the drive reported operation enabled",
                              p->target_velocity, static_cast<double>(x.t_ns) * 1e-9);
        }
        if (got < 3)
          seq.detail = fmt("motion at %.6f s after only %.0f of 0x06, 0x07, 0x0F",
                           static_cast<double>(x.t_ns) * 1e-9, got);
      }
    }
    seq.ok = got == 3;
    if (seq.ok)
      seq.detail = moved ? "0x06 -> 0x07 -> 0x0F before motion" : "0x06 -> 0x07 -> 0x0F (no motion recorded)";
    else if (seq.detail.empty())
      seq.detail = fmt("only %.0f of 0x06, 0x07, 0x0F seen", got);
    out.push_back(seq);
    out.push_back(motion);
  }
  return out;
}

CheckResult check_fault_reaction(const std::vector<RecordedFrame>& r, const HalConfig& c,
                                 const std::string& name, std::int64_t t_inject, std::int64_t deadline_ns,
                                 std::int64_t t_until) {
  DrivePdoReader reader(c);
  CheckResult res{name, false, ""};
  const std::size_t n = c.drives.size();
  std::vector<bool> stopped(n, false);
  std::size_t count = 0;
  std::int64_t t_react = -1;
  int after = 0;
  for (const auto& x : r) {
    if (!x.from_master || x.t_ns < t_inject || x.t_ns >= t_until) continue;
    const int i = reader.drive_of_rpdo(x.frame);
    if (i < 0) continue;
    const auto p = reader.rpdo(i, x.frame);
    if (!p) continue;
    const bool safe = p->target_velocity == 0 && !enabling(p->controlword);
    if (t_react < 0) {
      // Reaction: every drive got a quick stop / zero command after the injection.
      if (safe && p->controlword == kCwQuickStop && !stopped[static_cast<std::size_t>(i)]) {
        stopped[static_cast<std::size_t>(i)] = true;
        if (++count == n) t_react = x.t_ns;
      } else if (!safe) {
        std::fill(stopped.begin(), stopped.end(), false), count = 0;  // still moving: start over
      }
      continue;
    }
    ++after;
    if (!safe) {
      res.detail = fmt("drive %.0f got controlword 0x%04X, target %.0f after the reaction, before the reset",
                       i, p->controlword, p->target_velocity);
      return res;
    }
  }
  if (t_react < 0) {
    res.detail = "no quick stop to every drive after the injection";
    return res;
  }
  const double latency = static_cast<double>(t_react - t_inject) * 1e-9;
  res.ok = t_react - t_inject <= deadline_ns;
  res.detail = fmt("quick stop to all drives %.2f ms after the injection (deadline %.2f ms), ", latency * 1e3,
                   static_cast<double>(deadline_ns) * 1e-6) +
               fmt("%.0f commands after it, all zero / not enabling", after);
  return res;
}

CheckResult check_master_heartbeat_period(const std::vector<RecordedFrame>& r, const HalConfig& c,
                                          double tolerance) {
  CheckResult res{"master heartbeat period", false, ""};
  const std::uint32_t id = kHeartbeatBase + static_cast<std::uint32_t>(c.canopen.master_node_id);
  const double period = c.canopen.master_heartbeat_ms * 1e-3;
  std::vector<double> dts;
  std::int64_t last = -1;
  double worst = 0;
  for (const auto& x : r) {
    if (!x.from_master || x.frame.error || x.frame.id != id || x.frame.len != 1) continue;
    if (last >= 0) {
      dts.push_back(static_cast<double>(x.t_ns - last) * 1e-9);
      worst = std::max(worst, dts.back());
    }
    last = x.t_ns;
  }
  const int n = static_cast<int>(dts.size());
  if (n < 10) {
    res.detail = fmt("only %.0f heartbeat intervals recorded", n);
    return res;
  }
  std::nth_element(dts.begin(), dts.begin() + n / 2, dts.end());
  const double median = dts[static_cast<std::size_t>(n / 2)];
  res.ok = std::abs(median - period) <= tolerance * period;
  res.detail = fmt("median %.3f ms for %.0f ms configured, ", median * 1e3, period * 1e3) +
               fmt("longest %.3f ms, %.0f intervals", worst * 1e3, n) +
               fmt(" (allowed +-%.0f %%)", tolerance * 100);
  return res;
}

CheckResult check_max_sync_gap(const std::vector<RecordedFrame>& r, const HalConfig& c,
                               std::int64_t max_gap_ns, std::int64_t from_ns, std::int64_t to_ns,
                               const std::string& name) {
  CheckResult res{name, false, ""};
  std::int64_t last = -1, worst = 0, at = 0;
  int n = 0;
  for (const auto& x : r) {
    if (!x.from_master || !is_sync(x.frame, c.canopen.sync_cob_id)) continue;
    if (last >= 0 && x.t_ns >= from_ns && x.t_ns <= to_ns && x.t_ns - last > worst)
      worst = x.t_ns - last, at = last;
    last = x.t_ns;
    ++n;
  }
  res.ok = n >= 10 && worst <= max_gap_ns;
  res.detail =
      fmt("%.3f ms (from %.6f s), ", static_cast<double>(worst) * 1e-6, static_cast<double>(at) * 1e-9) +
      fmt("bound %.3f ms, %.0f SYNCs", static_cast<double>(max_gap_ns) * 1e-6, n);
  return res;
}

CheckResult check_stop_sequence(const std::vector<RecordedFrame>& r, const HalConfig& c,
                                const std::string& name, std::int64_t t_fault, std::int64_t deadline_ns) {
  DrivePdoReader reader(c);
  constexpr std::int64_t kEnd = std::numeric_limits<std::int64_t>::max();
  CheckResult reaction = check_fault_reaction(r, c, name, t_fault, deadline_ns, kEnd);
  CheckResult res{name, false, reaction.detail};
  if (!reaction.ok) return res;
  const std::size_t n = c.drives.size();
  std::vector<bool> disabled(n, false);
  std::size_t count = 0;
  std::int64_t t_disabled = -1, t_nmt = -1, t_8130 = -1;
  int after_nmt = 0;
  NmtCommand want = NmtCommand::enter_pre_operational;
  if (c.canopen.on_exit_nmt == ExitNmt::stopped) want = NmtCommand::stop;
  if (c.canopen.on_exit_nmt == ExitNmt::reset_communication) want = NmtCommand::reset_communication;
  for (const auto& x : r) {
    if (x.t_ns < t_fault) continue;
    if (!x.from_master) {
      if (const auto e = decode_emcy(x.frame); e && e->error_code == 0x8130 && t_8130 < 0) t_8130 = x.t_ns;
      continue;
    }
    if (t_nmt >= 0) {
      if (drive_of_rpdo(c, x.frame) >= 0 || is_sync(x.frame, c.canopen.sync_cob_id)) ++after_nmt;
      continue;
    }
    if (const int i = reader.drive_of_rpdo(x.frame); i >= 0) {
      const auto p = reader.rpdo(i, x.frame);
      if (p && p->controlword == kCwDisableVoltage && !disabled[static_cast<std::size_t>(i)]) {
        disabled[static_cast<std::size_t>(i)] = true;
        if (++count == n) t_disabled = x.t_ns;
      }
    }
    if (const auto m = decode_nmt(x.frame); m && t_disabled >= 0 && m->command == want && m->node == 0)
      t_nmt = x.t_ns;
  }
  if (t_disabled < 0) {
    res.detail += "; no disable voltage (0x00) to every drive";
  } else if (t_nmt < 0) {
    res.detail += fmt("; every drive disabled at +%.2f ms, but no NMT ",
                      static_cast<double>(t_disabled - t_fault) * 1e-6) +
                  to_string(c.canopen.on_exit_nmt);
  } else {
    res.ok = after_nmt == 0 && t_8130 < 0;
    res.detail +=
        fmt("; every drive disabled at +%.2f ms, NMT ", static_cast<double>(t_disabled - t_fault) * 1e-6) +
        to_string(c.canopen.on_exit_nmt) +
        fmt(" at +%.2f ms, %.0f RPDO/SYNC after it", static_cast<double>(t_nmt - t_fault) * 1e-6, after_nmt);
  }
  res.detail += t_8130 >= 0 ? fmt("; EMCY 0x8130 (heartbeat lost) at +%.2f ms",
                                  static_cast<double>(t_8130 - t_fault) * 1e-6)
                            : std::string("; no EMCY 0x8130");
  if (t_8130 >= 0) res.ok = false;
  return res;
}

}  // namespace tasc::hal::canopen
