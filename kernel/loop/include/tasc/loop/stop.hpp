// The loop's one job here: the stop on request. A signal handler counts requests in a
// lock-free atomic (RunSettings::stop_requests); `tasc set --mode stop` is a request too
// (commands.hpp). The cycle reads the counter once, at its boundary (the start of write()):
//   1st request  the commands ramp linearly to zero within StopSettings::ramp_seconds, each
//                actuator from its last command (0 s: zero at once), then the loop ends;
//                StopSettings::quick_stop: quick stop (RobotHardware::request_stop()) at once
//   2nd request  quick stop at once (also during the ramp), the loop ends
// Then the hardware's stop sequence runs (stop_hardware(): safe_stop), and the time series
// and the summary are complete up to the stop, with a note saying how it stopped.
// Real-time (poll_stop, begin_stop, stop_command): no allocation, lock or system call.
#pragma once

#include <tasc/loop/core.hpp>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <string>

namespace tasc::loop {

template <class Task>
bool LoopCore<Task>::stop_requested_now() const {
  return s.stop_requests && s.stop_requests->load(std::memory_order_acquire) > 0;
}

template <class Task>
void LoopCore<Task>::poll_stop() {
  if (!s.stop_requests) return;
  const int n = s.stop_requests->load(std::memory_order_acquire);
  if (n <= stop_seen) return;
  stop_seen = n;
  if (stopping == Stopping::no) {
    if (!stop_by_command && s.stop_signal) stop_signo = s.stop_signal->load(std::memory_order_acquire);
    begin_stop(n >= 2 || s.stop.quick_stop);  // two before the cycle saw one: the second's quick stop
  } else if (stopping == Stopping::ramp) {
    begin_stop(true);  // a second request while ramping
  }
}

template <class Task>
void LoopCore<Task>::begin_stop(bool quick) {
  if (stopping == Stopping::no) {
    result.stop.requested = true;
    result.stop.t = t_now;
    result.stop.ramp = quick ? 0.0 : s.stop.ramp_seconds;
    stop_t0 = t_now - dt;  // the last command before the ramp: it starts from there
    stop_from = last_cmd;
  } else if (quick && stopping == Stopping::ramp) {
    result.stop.quick_t = t_now;
  }
  if (quick) {
    hw->request_stop();  // this cycle's write is the quick stop (the hardware goes to error)
    stopping = Stopping::quick;
    result.stop.quick = true;
  } else {
    stopping = Stopping::ramp;
  }
}

template <class Task>
void LoopCore<Task>::stop_command(bool zero) {
  if (stopping == Stopping::no) return;
  if (stopping == Stopping::ramp) {
    const double r = s.stop.ramp_seconds;
    const double left = r > 0 ? 1.0 - (t_now - stop_t0) / r : 0.0;
    const double f = left > 1e-9 ? left : 0.0;
    cmd = stop_from * f;
    stop_done = f == 0.0;
  } else {
    stop_done = true;
  }
  if (zero || mode == LoopMode::hold || stopping == Stopping::quick) cmd.setZero();
  if (zero || mode == LoopMode::hold) stop_done = true;  // zero already: nothing left to ramp
  if (stop_done) result.stop.ended = t_now;
}

template <class Task>
std::string LoopCore<Task>::stop_by() const {
  if (stop_by_command) return "command (mode stop)";
  const int signo = stop_signo > 0  ? stop_signo
                    : s.stop_signal ? s.stop_signal->load(std::memory_order_acquire)
                                    : 0;
  if (signo <= 0) return "request";
  const char* abbrev = sigabbrev_np(signo);
  return abbrev ? std::string("signal (SIG") + abbrev + ")" : "signal " + std::to_string(signo);
}

template <class Task>
void LoopCore<Task>::stop_note() {
  if (!result.stop.requested) return;
  auto& st = result.stop;
  st.by = stop_by();
  char b[200];
  if (st.quick && st.quick_t < 0)
    std::snprintf(b, sizeof b, "stopped by %s at t = %.3f s: quick stop", st.by.c_str(), st.t);
  else if (st.quick)
    std::snprintf(b, sizeof b,
                  "stopped by %s at t = %.3f s: ramp to zero in %.2f s, quick stop at t = %.3f s (a second "
                  "request)",
                  st.by.c_str(), st.t, st.ramp, st.quick_t);
  else
    std::snprintf(b, sizeof b, "stopped by %s at t = %.3f s: ramp to zero in %.2f s", st.by.c_str(), st.t,
                  st.ramp);
  result.notes.emplace_back(b);
}

}  // namespace tasc::loop
