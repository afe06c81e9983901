// The loop's one job here: the logging thread of a real-time run. It drains the runner's
// ring, keeps the first record of every decimation slot and the last one, prints progress,
// hands every record to the telemetry, until the runner has finished and the ring is empty.
// A record with a latched runner fault (a hardware error, a hung read or write) ends the run:
// the cycle already commands zero / quick stop, the run's stop sequence follows at once
// instead of after the remaining periods. Not real-time.
#pragma once

#include <tasc/loop/commands.hpp>
#include <tasc/loop/core.hpp>
#include <tasc/loop/progress.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <thread>

namespace tasc::loop {

/// The logging thread: drains the ring, keeps the first record of every decimation slot
/// and the last one, until the runner has finished and the ring is empty.
template <class Task, class Runner>
void consume(Runner& runner, LoopCore<Task>& w, const std::atomic<bool>& producer_done) {
  using Row = typename LoopCore<Task>::Row;
  auto& ring = runner.ring();
  const auto width = static_cast<std::size_t>(w.columns);
  std::uint64_t last_slot = 0, last_logged = 0;
  bool any = false;
  Row last;
  LoopState state;
  bool fault_seen = false;
  const auto log = [&](const Row& r) {
    w.result.data.insert(w.result.data.end(), r.values.begin(), r.values.begin() + static_cast<long>(width));
    ++w.result.realtime.rows_from_ring;
    last_logged = r.period;
  };
  for (;;) {
    const bool done = producer_done.load(std::memory_order_acquire);
    while (const auto* rec = ring.front()) {
      const Row& r = rec->state;
      const std::uint64_t slot = r.period / static_cast<std::uint64_t>(w.decimation);
      if (!any || slot > last_slot) log(r);
      if (w.progress_due(r.values[0])) w.progress(r.values, static_cast<long long>(runner.overruns()), false);
      if (LoopTelemetry* tel = w.s.telemetry) publish(*tel, runner, w, rec->timing, r, state);
      if (rec->timing.faults != 0 && !fault_seen) {
        fault_seen = true;
        runner.request_stop();
        char note[160];
        std::snprintf(note, sizeof note,
                      "the loop stopped at %.3f s on a fault (%s): the drives were stopped", r.values[0],
                      realtime::runner_faults_text(rec->timing.faults).c_str());
        w.result.notes.emplace_back(note);
      }
      last_slot = slot;
      any = true;
      last = r;
      ring.release();
    }
    if (done) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (any && last.period != last_logged) log(last);
  if (any) w.progress(last.values, static_cast<long long>(runner.overruns()), true);
}

}  // namespace tasc::loop
