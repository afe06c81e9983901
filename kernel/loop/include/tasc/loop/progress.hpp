// The loop's one job here: progress output. A line on stderr every progress_interval of
// simulated time (outputs within tolerance, the worst one, overruns, faults), rewritten in
// place on a terminal; at log level info and above (--log-level warn or error: none). Not
// real-time: the fast loop or the logging thread.
#pragma once

#include <tasc/loop/core.hpp>
#include <tasc/loop/log.hpp>

#include <cmath>
#include <cstdio>

namespace tasc::loop {

/// Progress (not real-time: the fast loop or the logging thread): a line on stderr every
/// progress_interval of simulated time, rewritten in place on a terminal.
template <class Task>
bool LoopCore<Task>::progress_due(double t) const {
  return s.progress_interval > 0 && t + 1e-9 >= next_progress && log_enabled(LogLevel::info);
}

template <class Task>
void LoopCore<Task>::progress(const Values& v, long long overruns, bool last) {
  if (!(s.progress_interval > 0) || !log_enabled(LogLevel::info)) return;
  const double t = v[0];
  if (last && t == printed_t) {  // the last line is out already: end it on a terminal
    if (progress_tty) std::fputc('\n', stderr);
    return;
  }
  printed_t = t;
  next_progress = (std::floor(t / s.progress_interval + 1e-9) + 1) * s.progress_interval;
  const auto& info = Task::info();
  double worst = -1;
  int worst_i = -1, seen = 0, inside = 0;
  for (int i = 0; i < ny; ++i) {
    if (v[static_cast<size_t>(3 + 3 * i)] == 0) continue;  // not valid: not seen
    ++seen;
    const double tol = info.outputs[static_cast<size_t>(i)].tolerance;
    const double e = std::abs(v[static_cast<size_t>(1 + 3 * i)] - v[static_cast<size_t>(2 + 3 * i)]) /
                     (tol > 0 ? tol : 1.0);
    if (e <= 1) ++inside;
    if (e > worst) worst = e, worst_i = i;
  }
  char over[48] = "";
  if (overruns >= 0) std::snprintf(over, sizeof over, ", %lld overruns", overruns);
  const auto faults = static_cast<unsigned>(v[static_cast<size_t>(columns - 1)]);
  char fault[32] = "";
  if (faults) std::snprintf(fault, sizeof fault, ", FAULTS 0x%x", faults);
  std::fprintf(stderr, "%sprogress: t %6.2f / %.2f s, %2d of %d outputs within tolerance (%d seen)",
               progress_tty ? "\r" : "", t, s.seconds, inside, ny, seen);
  if (worst_i >= 0)
    std::fprintf(stderr, ", worst %s at %.3g x tolerance", info.outputs[static_cast<size_t>(worst_i)].name,
                 worst);
  std::fprintf(stderr, "%s%s%s", over, fault, progress_tty && !last ? "\x1b[K" : "\n");
  if (progress_tty && last) std::fputc('\n', stderr);
  std::fflush(stderr);
}
}  // namespace tasc::loop
