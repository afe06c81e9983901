#include <tasc/hal/canopen/cia402.hpp>
#include <tasc/hal/canopen/frame_recorder.hpp>
#include <tasc/hal/canopen/protocol.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tasc::hal::canopen {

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
int drive_of_tpdo1(const HalConfig& c, const CanFrame& f) {
  for (std::size_t i = 0; i < c.drives.size(); ++i)
    if (!f.error && f.id == c.drives[i].tpdo1_cob_id) return static_cast<int>(i);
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
    int got = 0;
    bool enabled = false, moved = false;
    for (const auto& x : r) {
      if (!x.from_master && drive_of_tpdo1(c, x.frame) == static_cast<int>(i))
        if (const auto p = decode_tpdo1(x.frame))
          enabled = state_from_statusword(p->statusword) == Cia402State::operation_enabled;
      if (!x.from_master || drive_of_rpdo(c, x.frame) != static_cast<int>(i)) continue;
      const auto p = decode_rpdo1(x.frame);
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
  CheckResult res{name, false, ""};
  const std::size_t n = c.drives.size();
  std::vector<bool> stopped(n, false);
  std::size_t count = 0;
  std::int64_t t_react = -1;
  int after = 0;
  for (const auto& x : r) {
    if (!x.from_master || x.t_ns < t_inject || x.t_ns >= t_until) continue;
    const int i = drive_of_rpdo(c, x.frame);
    if (i < 0) continue;
    const auto p = decode_rpdo1(x.frame);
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
    if (const int i = drive_of_rpdo(c, x.frame); i >= 0) {
      const auto p = decode_rpdo1(x.frame);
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
