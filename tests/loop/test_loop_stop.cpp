// The stop on request (kernel/loop stop.hpp) on the sim backend, in simulated time: the
// request comes at an exact cycle (the test hardware raises it, as a signal handler counts
// it), so every figure here is exact, whatever the machine's load.
#include <gtest/gtest.h>
#include <tasc/loop/closed_loop.hpp>

#include <rosta/rosta.hpp>

#include <support/stop_test_hardware.hpp>

#include <cmath>
#include <string>
#include <vector>

namespace {

using tasc::loop::RunNotStarted;
using tasc::loop::RunResult;
using tasc::loop::RunSettings;
using tasc::test::StopTestSim;
using Rosta = tasc::tasks::rosta::Task;

RunSettings stop_settings() {
  StopTestSim::reset();
  RunSettings s;
  s.seconds = 6;
  s.log_rate = s.rate;  // every cycle a row: the ramp is checked row by row
  s.stop_requests = &StopTestSim::requests;
  s.stop_signal = &StopTestSim::signal;
  return s;
}

RunResult run(const RunSettings& s) {
  return tasc::loop::ClosedLoop<Rosta>(s, &tasc::test::open_stop_test_sim).run();
}

std::vector<std::string> command_columns(const RunResult& r) {
  std::vector<std::string> c;
  for (const auto& n : r.columns)
    if (n.rfind("cmd.", 0) == 0) c.push_back(n);
  return c;
}

bool has_note(const RunResult& r, const std::string& text) {
  for (const auto& n : r.notes)
    if (n == text) return true;
  return false;
}

// The first request at t = 2 s: the commands ramp linearly to zero within 0.5 s, each from
// its last command, monotonically; the loop ends with the ramp; every row up to the stop is
// there; the note says how; the stop sequence ran.
TEST(LoopStop, FirstRequestRampsTheCommandsToZeroThenTheLoopEnds) {
  RunSettings s = stop_settings();
  StopTestSim::raise[0] = {2.0, 1};
  const RunResult r = run(s);
  ASSERT_TRUE(r.stop.requested);
  EXPECT_FALSE(r.stop.quick);
  EXPECT_NEAR(r.stop.t, 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.stop.ramp, 0.5);
  // Ends when the ramp reaches zero: 2 s + 0.5 s - one period (the ramp starts from the
  // last command, one period before the request was seen), within a period.
  EXPECT_NEAR(r.stop.ended, 2.499, 0.5e-3);
  EXPECT_EQ(r.cycles, static_cast<int>(std::lround(r.stop.ended * s.rate)) + 1);
  EXPECT_EQ(r.rows(), static_cast<size_t>(r.cycles));  // every cycle's row, up to the last
  EXPECT_NEAR(r.at(r.rows() - 1, "t"), r.stop.ended, 1e-9);
  EXPECT_DOUBLE_EQ(r.seconds, r.stop.ended);
  EXPECT_TRUE(has_note(r, "stopped by signal (SIGTERM) at t = 2.000 s: ramp to zero in 0.50 s"))
      << (r.notes.empty() ? "no note" : r.notes.back());
  EXPECT_FALSE(StopTestSim::quick_stop_seen);
  EXPECT_TRUE(r.hardware.stop_sequence_ok);
  EXPECT_TRUE(r.hardware.fault.empty()) << r.hardware.fault;

  const auto cmds = command_columns(r);
  ASSERT_EQ(cmds.size(), 8u);
  const size_t first = static_cast<size_t>(std::lround(r.stop.t * s.rate));  // the row of the request
  int moving = 0;
  for (const auto& c : cmds) {
    const double before = r.at(first - 1, c);  // the last command before the ramp
    if (std::abs(before) > 1e-9) ++moving;
    double previous = before;
    for (size_t k = first; k < r.rows(); ++k) {
      const double v = r.at(k, c);
      EXPECT_LE(std::abs(v), std::abs(previous) + 1e-15) << c << " grew at t " << r.at(k, "t");
      EXPECT_GE(v * before, 0.0) << c << " changed sign at t " << r.at(k, "t");
      // Linear: (1 - (t - t_stop + dt) / ramp) of the command before.
      const double f = std::max(0.0, 1.0 - (r.at(k, "t") - (r.stop.t - 1.0 / s.rate)) / 0.5);
      EXPECT_NEAR(v, before * f, 1e-9 * std::max(1.0, std::abs(before))) << c << " at t " << r.at(k, "t");
      previous = v;
    }
    EXPECT_EQ(r.at(r.rows() - 1, c), 0.0) << c;
  }
  EXPECT_GE(moving, 4) << "the commands were zero before the stop: the ramp shows nothing";
}

// A second request while ramping: quick stop at once (the hardware's stop request), the
// loop ends in that cycle.
TEST(LoopStop, SecondRequestIsQuickStopAtOnce) {
  RunSettings s = stop_settings();
  StopTestSim::raise[0] = {2.0, 1};
  StopTestSim::raise[1] = {2.2, 2};
  const RunResult r = run(s);
  ASSERT_TRUE(r.stop.requested);
  EXPECT_TRUE(r.stop.quick);
  EXPECT_NEAR(r.stop.quick_t, 2.2, 1e-9);
  EXPECT_NEAR(r.stop.ended, 2.2, 1e-9);
  EXPECT_EQ(r.rows(), static_cast<size_t>(r.cycles));
  EXPECT_TRUE(StopTestSim::quick_stop_seen);
  for (const auto& c : command_columns(r)) EXPECT_EQ(r.at(r.rows() - 1, c), 0.0) << c;
  EXPECT_TRUE(r.hardware.fault.empty()) << "a requested quick stop is no fault: " << r.hardware.fault;
  EXPECT_TRUE(
      has_note(r,
               "stopped by signal (SIGTERM) at t = 2.000 s: ramp to zero in 0.50 s, quick stop at t = "
               "2.200 s (a second request)"))
      << (r.notes.empty() ? "no note" : r.notes.back());
}

// StopSettings::quick_stop, and a ramp of 0 s: the first request ends the loop in its cycle.
TEST(LoopStop, QuickStopOrNoRampEndsAtOnce) {
  for (const bool quick : {true, false}) {
    RunSettings s = stop_settings();
    s.stop.quick_stop = quick;
    s.stop.ramp_seconds = 0;
    StopTestSim::raise[0] = {1.5, 1};
    const RunResult r = run(s);
    ASSERT_TRUE(r.stop.requested) << quick;
    EXPECT_EQ(r.stop.quick, quick);
    EXPECT_NEAR(r.stop.ended, 1.5, 1e-9) << quick;
    EXPECT_EQ(StopTestSim::quick_stop_seen, quick);
    for (const auto& c : command_columns(r)) EXPECT_EQ(r.at(r.rows() - 1, c), 0.0) << c;
    EXPECT_TRUE(has_note(r, quick ? "stopped by signal (SIGTERM) at t = 1.500 s: quick stop"
                                  : "stopped by signal (SIGTERM) at t = 1.500 s: ramp to zero in 0.00 s"))
        << (r.notes.empty() ? "no note" : r.notes.back());
  }
}

// Two requests before the cycle saw the first: quick stop.
TEST(LoopStop, TwoRequestsAtOnceAreQuickStop) {
  RunSettings s = stop_settings();
  StopTestSim::raise[0] = {1.0, 2};
  const RunResult r = run(s);
  EXPECT_TRUE(r.stop.quick);
  EXPECT_NEAR(r.stop.ended, 1.0, 1e-9);
  EXPECT_TRUE(StopTestSim::quick_stop_seen);
}

// The same paced in real time (simulated time on the sim backend).
TEST(LoopStop, RealtimeLoopStopsToo) {
  RunSettings s = stop_settings();
  s.rate = 200;
  s.log_rate = 200;
  s.seconds = 3;
  StopTestSim::raise[0] = {0.5, 1};
  s.stop.ramp_seconds = 0.25;
  const RunResult fast = run(s);
  s.realtime = true;
  s.rt.warn = false;
  StopTestSim::requests = 0;
  StopTestSim::signal = 0;
  const RunResult rt = run(s);
  ASSERT_TRUE(rt.stop.requested);
  EXPECT_EQ(rt.realtime.report.faults, 0u);
  EXPECT_NEAR(fast.stop.t, 0.5, 1e-12);
  EXPECT_NEAR(fast.stop.ended, 0.745, 1e-9);
  // Paced: periods may be skipped on a loaded machine (the skip policy): the request is seen
  // by the first cycle at or after 0.5 s, the ramp ends with the first cycle at or after its
  // end; the last row is the stop's, all commands zero.
  EXPECT_GE(rt.stop.t, 0.5 - 1e-12);
  EXPECT_GE(rt.stop.ended, rt.stop.t + 0.25 - 1.0 / s.rate - 1e-9);
  EXPECT_LT(rt.stop.ended, s.seconds);
  EXPECT_NEAR(rt.at(rt.rows() - 1, "t"), rt.stop.ended, 1e-9);
  for (const auto& c : command_columns(rt)) EXPECT_EQ(rt.at(rt.rows() - 1, c), 0.0) << c;
  EXPECT_NE(rt.notes.back().find("stopped by signal (SIGTERM) at t = "), std::string::npos)
      << rt.notes.back();
}

// A request during the bring-up: nothing moves, the stop sequence runs, RunNotStarted.
TEST(LoopStop, RequestDuringTheBringUpEndsTheRunBeforeTheLoop) {
  RunSettings s = stop_settings();
  StopTestSim::raise[0] = {0.0, 1};  // the bring-up's first read
  try {
    run(s);
    FAIL() << "the run started";
  } catch (const RunNotStarted& e) {
    EXPECT_EQ(e.reason, RunNotStarted::Reason::stop_requested);
    EXPECT_TRUE(e.stop_sequence_ok);
    EXPECT_EQ(std::string(e.what()),
              "run: stopped by signal (SIGTERM) during the bring-up (the drives enabled)");
  }
  EXPECT_TRUE(StopTestSim::quick_stop_seen);
  EXPECT_EQ(StopTestSim::largest_write, 0.0);
}

// Drives that must be moved to the start pose (they cannot be put there): the plan is asked
// for; no: nothing moves, the run ends (RunNotStarted, not_confirmed).
TEST(LoopStop, StartMoveNotConfirmedMovesNothing) {
  RunSettings s = stop_settings();
  s.rate = 100;
  s.log_rate = 100;
  StopTestSim::refuse_start_pose = true;
  std::string asked;
  s.confirm_start_move = [&asked](const std::string& plan) {
    asked = plan;
    return false;
  };
  try {
    run(s);
    FAIL() << "the run started";
  } catch (const RunNotStarted& e) {
    EXPECT_EQ(e.reason, RunNotStarted::Reason::not_confirmed);
    EXPECT_EQ(std::string(e.what()), "run: the start move was not confirmed");
    EXPECT_TRUE(e.stop_sequence_ok);
  }
  EXPECT_EQ(StopTestSim::largest_write, 0.0) << "a drive moved";
  EXPECT_NE(asked.find("the start move (every drive at once"), std::string::npos) << asked;
  EXPECT_NE(asked.find("  drive 0: 0.000 -> "), std::string::npos) << asked;
  EXPECT_NE(asked.find(" rad/s)\n"), std::string::npos) << asked;
  EXPECT_NE(asked.find("  drive 7: stays at"), std::string::npos) << asked;  // a wheel
  EXPECT_NE(asked.find("  total: 6 of 8 drives move"), std::string::npos) << asked;
}

// The built-in simulation is put at the start pose: it never asks.
TEST(LoopStop, TheSimulationNeverAsksToMove) {
  RunSettings s = stop_settings();
  s.seconds = 0.1;
  bool asked = false;
  s.confirm_start_move = [&asked](const std::string&) { return asked = true; };
  const RunResult r = run(s);
  EXPECT_FALSE(asked);
  EXPECT_FALSE(r.stop.requested);
}

TEST(LoopStop, SettingsAreChecked) {
  RunSettings s;
  s.stop.ramp_seconds = -1;
  EXPECT_THROW(tasc::loop::validate(s), std::invalid_argument);
  s.stop.ramp_seconds = std::nan("");
  try {
    tasc::loop::validate(s, tasc::loop::SettingNames::options);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "run: --stop-ramp: must be a finite number in [0, 60] s, got nan");
  }
  s.stop.ramp_seconds = 0.5;
  s.require_rt = true;  // not real-time
  try {
    tasc::loop::validate(s, tasc::loop::SettingNames::options);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "run: --require-rt needs the real-time loop (not --fast)");
  }
  s.realtime = true;
  s.rt.lock_memory = false;
  EXPECT_THROW(tasc::loop::validate(s), std::invalid_argument);
}

}  // namespace
