// The cart pose by wheel odometry (the same on both backends for the same wheel motion),
// the stop request from another thread (the watchdog's zero command) on both backends,
// the positioning move, and hal configuration lines for errors found after parsing.
#include <gtest/gtest.h>
#include <tasc/hal/canopen/frame_recorder.hpp>
#include <tasc/hal/canopen/simulated_drive.hpp>
#include <tasc/hal/canopen_backend.hpp>
#include <tasc/hal/sim_backend.hpp>

#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

namespace {
using namespace tasc::hal;

HalConfig example(const char* name) {
  return load_hal_config(std::string(TASC_SOURCE_DIR) + "/hal/config/" + name);
}

using DriveClock = canopen::DriveSetClock;

// The CANopen backend on in-process simulated drives over the in-memory bus.
struct CanRig {
  explicit CanRig(const HalConfig& cfg)
      : c(cfg), net(2), drives(c, net.endpoint(1)), clock(drives), hw(c, net.endpoint(0), clock) {
    drives.power_on(clock.now);
  }
  HalConfig c;
  canopen::InMemoryCanNetwork net;
  canopen::SimulatedDriveSet drives;
  DriveClock clock;
  CanopenBackend hw;
  std::int64_t period() const { return static_cast<std::int64_t>(c.canopen.sync_period_s * 1e9); }
};

// Wheel speeds that drive forward, turn both ways and reverse (rad/s at the wheel).
void wheel_profile(double t, std::vector<double>& v) {
  std::fill(v.begin(), v.end(), 0.0);
  v[v.size() - 2] = 2.0 + 1.5 * std::sin(1.1 * t);
  v[v.size() - 1] = 1.0 + 2.5 * std::cos(0.7 * t);
}

TEST(WheelOdometry, StraightArcAndTurnOnTheSpot) {
  WheelOdometry o({0.1, 0.5});
  EXPECT_FALSE(o.pose().valid);
  o.update(1, 1, 5);  // before reset: nothing
  EXPECT_FALSE(o.pose().valid);
  o.reset(1, 2, 0, 10, 20, 0);
  o.update(11, 21, 7);  // both wheels 1 rad forward: 0.1 m along x
  EXPECT_NEAR(o.pose().x, 1.1, 1e-15);
  EXPECT_NEAR(o.pose().y, 2.0, 1e-15);
  EXPECT_EQ(o.pose().stamp_ns, 7);
  o.update(11 - 2.5 * M_PI / 2, 21 + 2.5 * M_PI / 2, 8);  // on the spot: +pi/2 (0.25 m arm, 0.1 m wheel)
  EXPECT_NEAR(o.pose().heading, M_PI / 2, 1e-12);
  EXPECT_NEAR(o.pose().x, 1.1, 1e-12);
  o.reset(0, 0, 0, 0, 0, 0);
  o.update(M_PI * 2.5, M_PI * 7.5, 1);  // a quarter circle of radius 0.5 m (right wheel 3x the left)
  EXPECT_NEAR(o.pose().heading, M_PI, 1e-12);
  EXPECT_NEAR(o.pose().x, 0.0, 1e-12);
  EXPECT_NEAR(o.pose().y, 1.0, 1e-12);
}

TEST(CartPose, SimAndSocketcanGiveTheSamePoseForTheSameWheelMotion) {
  const HalConfig c = example("socketcan.yaml");
  CanRig can(c);
  ASSERT_TRUE(can.hw.configure() && can.hw.activate()) << can.hw.fault().text();
  SimBackend sim(example("socketcan.yaml"));  // the same drives and geometry, simulated
  ASSERT_TRUE(sim.configure() && sim.activate());
  ASSERT_TRUE(can.hw.has_cart() && sim.has_cart());
  EXPECT_EQ(can.hw.cart_geometry().track, c.cart.track);

  const std::int64_t T = can.period();
  ASSERT_TRUE(can.hw.read(can.clock.now));
  ASSERT_TRUE(sim.read(0));
  ASSERT_TRUE(can.hw.set_cart_pose(0.5, -0.2, 0.3, can.clock.now));
  ASSERT_TRUE(sim.set_cart_pose(0.5, -0.2, 0.3, 0));
  std::vector<double> v(8);
  const int cycles = 3000;  // 6 s at 500 Hz
  for (int k = 0; k < cycles; ++k) {
    wheel_profile(k * 2e-3, v);
    ASSERT_TRUE(can.hw.write(can.clock.now, v));
    ASSERT_TRUE(sim.write(std::int64_t{k} * T, v));
    can.clock.sleep_ns(T);
    ASSERT_TRUE(can.hw.read(can.clock.now)) << can.hw.fault().text();
    ASSERT_TRUE(sim.read(std::int64_t{k + 1} * T));
  }
  // The bus adds one period of delay: the wheels' last command came back in the last read
  // on sim, one read later over CAN. Two more zero cycles on both and they stand still.
  std::fill(v.begin(), v.end(), 0.0);
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(can.hw.write(can.clock.now, v));
    ASSERT_TRUE(sim.write(std::int64_t{cycles + k} * T, v));
    can.clock.sleep_ns(T);
    ASSERT_TRUE(can.hw.read(can.clock.now));
    ASSERT_TRUE(sim.read(std::int64_t{cycles + k + 1} * T));
  }
  const CartPose a = sim.cart_pose(), b = can.hw.cart_pose();
  ASSERT_TRUE(a.valid && b.valid);
  EXPECT_GT(std::hypot(a.x - 0.5, a.y + 0.2), 0.5);  // it really drove
  EXPECT_GT(std::abs(a.heading - 0.3), 0.5);         // and turned
  // Within what the encoders resolve: a wheel count is 2 pi / (4096 * 20) rad, 7.7e-6 m at
  // the rim. Measured: 3e-6 m and 3e-6 rad apart after 6 s of driving and turning.
  EXPECT_NEAR(b.x, a.x, 5e-5);
  EXPECT_NEAR(b.y, a.y, 5e-5);
  EXPECT_NEAR(b.heading, a.heading, 5e-5);
  // The wheel angles themselves agree to a few counts.
  const double count = 2 * M_PI / (4096 * 20);
  std::printf("cart pose sim (%.6f, %.6f, %.6f), socketcan (%.6f, %.6f, %.6f)\n", a.x, a.y, a.heading, b.x,
              b.y, b.heading);
  EXPECT_NEAR(can.hw.drive(6).position, sim.drive(6).position, 4 * count);
  EXPECT_NEAR(can.hw.drive(7).position, sim.drive(7).position, 4 * count);
}

TEST(StopRequest, FromAnotherThreadQuickStopsEveryCanopenDriveUntilRecover) {
  CanRig r(example("socketcan.yaml"));
  ASSERT_TRUE(r.hw.configure() && r.hw.activate()) << r.hw.fault().text();
  std::vector<double> v(8, 0.3);
  for (int k = 0; k < 20; ++k) {
    r.clock.sleep_ns(r.period());
    ASSERT_TRUE(r.hw.read(r.clock.now));
    ASSERT_TRUE(r.hw.write(r.clock.now, v));
  }
  EXPECT_GT(r.drives.drive(0).velocity_rad_s(), 0.2);
  EXPECT_FALSE(r.hw.stop_requested());
  std::thread watchdog([&] { r.hw.request_stop(); });  // the watchdog thread's zero command
  watchdog.join();
  EXPECT_TRUE(r.hw.stop_requested());
  // Honoured by the cycle thread's very next call, here write() (the read was before).
  EXPECT_FALSE(r.hw.write(r.clock.now, v));
  EXPECT_EQ(r.hw.state(), LifecycleState::error);
  EXPECT_NE(r.hw.fault().text().find("stop requested"), std::string::npos) << r.hw.fault().text();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(r.hw.master().last_controlword(i), canopen::kCwQuickStop) << i;
  // Every later write still asks to move: nothing but quick stop with zero reaches the drives.
  for (int k = 0; k < 10; ++k) {
    r.clock.sleep_ns(r.period());
    EXPECT_FALSE(r.hw.read(r.clock.now));
    EXPECT_FALSE(r.hw.write(r.clock.now, v));
    for (int i = 0; i < 8; ++i) EXPECT_EQ(r.hw.master().last_controlword(i), canopen::kCwQuickStop);
  }
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(r.drives.drive(i).velocity_rad_s(), 0.0) << i;
    EXPECT_NE(r.drives.drive(i).state(), canopen::Cia402State::operation_enabled) << i;
  }
  EXPECT_FALSE(r.hw.activate());  // no way back but recover()
  ASSERT_TRUE(r.hw.recover());
  EXPECT_FALSE(r.hw.stop_requested());
  ASSERT_TRUE(r.hw.configure() && r.hw.activate()) << r.hw.fault().text();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(r.drives.drive(i).state(), canopen::Cia402State::operation_enabled);
}

TEST(StopRequest, BeforeAReadStopsTheSimulatedDrivesToo) {
  SimBackend hw(example("sim.yaml"));
  ASSERT_TRUE(hw.configure() && hw.activate());
  std::vector<double> v(8, 0.5);
  ASSERT_TRUE(hw.read(0));
  ASSERT_TRUE(hw.write(0, v));
  ASSERT_TRUE(hw.read(100'000'000));
  const double moved = hw.drive(2).position;
  EXPECT_NEAR(moved, 0.05, 1e-12);
  std::thread([&] { hw.request_stop(); }).join();
  EXPECT_FALSE(hw.read(200'000'000));  // honoured here
  EXPECT_EQ(hw.state(), LifecycleState::error);
  EXPECT_FALSE(hw.write(200'000'000, v));  // zero
  EXPECT_EQ(hw.drive(2).state, DriveState::fault);
  ASSERT_TRUE(hw.recover() && hw.configure() && hw.activate());
  ASSERT_TRUE(hw.read(300'000'000));
  ASSERT_TRUE(hw.read(400'000'000));
  EXPECT_EQ(hw.drive(2).position, moved);  // the stopped command was never integrated again
}

TEST(MoveDrivesTo, ReachesTheTargetOverTheBus) {
  CanRig r(example("socketcan.yaml"));
  ASSERT_TRUE(r.hw.configure() && r.hw.activate()) << r.hw.fault().text();
  const std::vector<double> target{0.3, -0.2, 0.1, 0.05, -0.4, 0.25, 0.0, 0.0};
  MoveSettings m;
  m.period_ns = r.period();
  m.tolerance = 1e-4;
  m.max_velocity.fill(1.0);
  std::string error;
  ASSERT_TRUE(move_drives_to(r.hw, r.clock, target, m, error)) << error;
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(r.hw.drive(i).position, target[static_cast<std::size_t>(i)], 1e-4) << i;
    EXPECT_NEAR(r.drives.drive(i).position_rad(), target[static_cast<std::size_t>(i)], 2e-4) << i;
  }
  m.timeout_s = 0.05;  // too short for 10 rad at 1 rad/s
  std::vector<double> far(8, 10.0);
  EXPECT_FALSE(move_drives_to(r.hw, r.clock, far, m, error));
  EXPECT_NE(error.find("not within"), std::string::npos) << error;
  EXPECT_FALSE(move_drives_to(r.hw, r.clock, std::vector<double>(3, 0.0), m, error));
  EXPECT_NE(error.find("3 targets for 8 drives"), std::string::npos) << error;
}

// ----- issue 11: a fault in any phase reaches every drive, and the exit leaves them safe -----

// A clock that injects a drive-side fault at a given time while the backend waits.
class FaultAt : public Clock {
 public:
  explicit FaultAt(canopen::SimulatedDriveSet& d) : d_(d) {}
  std::int64_t now_ns() override { return now; }
  void sleep_ns(std::int64_t ns) override {
    const std::int64_t end = now + ns;
    while (now < end) {
      d_.process(now = std::min(end, now + 100'000));
      if (rec) rec->set_time(now);
      if (at > 0 && now >= at) {
        at = 0;
        injected = now;
        EXPECT_EQ(d_.command(command, now), "");
      }
    }
  }
  std::int64_t now = 1'000'000'000, at = 0, injected = 0;
  std::string command;
  canopen::RecordingBus* rec = nullptr;  // stamped with the time as it advances

 private:
  canopen::SimulatedDriveSet& d_;
};

// The backend (a unique_ptr: the tests destroy it) on recorded in-memory frames.
struct StopRig {
  explicit StopRig(const HalConfig& cfg)
      : c(cfg),
        net(2),
        drives(c, net.endpoint(1)),
        clock(drives),
        recorder(1 << 20),
        rbus(net.endpoint(0), recorder) {
    clock.rec = &rbus;
    rbus.set_time(clock.now);
    drives.power_on(clock.now);
    hw = std::make_unique<CanopenBackend>(c, rbus, clock);
  }
  HalConfig c;
  canopen::InMemoryCanNetwork net;
  canopen::SimulatedDriveSet drives;
  FaultAt clock;
  canopen::FrameRecorder recorder;
  canopen::RecordingBus rbus;
  std::unique_ptr<CanopenBackend> hw;
  std::int64_t period() const { return static_cast<std::int64_t>(c.canopen.sync_period_s * 1e9); }
  void start() { ASSERT_TRUE(hw->configure() && hw->activate()) << hw->fault().text(); }
  // The first time at or after t at which every drive got quick stop with zero (-1: never).
  std::int64_t quick_stop_to_all_after(std::int64_t t) const {
    std::vector<bool> got(c.drives.size(), false);
    std::size_t n = 0;
    for (const auto& x : recorder.frames()) {
      if (!x.from_master || x.t_ns < t) continue;
      for (std::size_t i = 0; i < c.drives.size(); ++i)
        if (x.frame.id == c.drives[i].rpdo1_cob_id) {
          const auto p = canopen::decode_rpdo1(x.frame);
          if (p && p->controlword == canopen::kCwQuickStop && p->target_velocity == 0 && !got[i]) {
            got[i] = true;
            if (++n == got.size()) return x.t_ns;
          }
        }
    }
    return -1;
  }
  // Frames the master sent from t on: SYNC times.
  std::vector<std::int64_t> syncs() const {
    std::vector<std::int64_t> t;
    for (const auto& x : recorder.frames())
      if (x.from_master && canopen::is_sync(x.frame, c.canopen.sync_cob_id)) t.push_back(x.t_ns);
    return t;
  }
};

// issue 11: an EMCY from node 3 during the start move; before, move_drives_to returned on
// the failed read without a write, and the other drives ran on at their last velocity.
TEST(StartMoveFault, EmcyQuickStopsEveryDriveWithinOneCycle) {
  for (const std::string command : {"fault 3 0x2310", "heartbeat-stop 3"}) {
    StopRig r(example("socketcan.yaml"));
    r.start();
    const std::vector<double> target(8, 0.5);  // 0.5 s at 1 rad/s: the fault comes mid-move
    MoveSettings m;
    m.period_ns = r.period();
    m.max_velocity.fill(1.0);
    r.clock.at = r.clock.now + 200'000'000;
    r.clock.command = command;
    std::string error;
    EXPECT_FALSE(move_drives_to(*r.hw, r.clock, target, m, error));
    EXPECT_EQ(r.hw->state(), LifecycleState::error) << command;
    const std::int64_t fault_seen = r.clock.injected;
    ASSERT_GT(fault_seen, 0);
    const std::int64_t stop = r.quick_stop_to_all_after(fault_seen);
    ASSERT_GT(stop, 0) << command << ": no quick stop after the fault (" << error << ")";
    // The EMCY: the next cycle; the heartbeat: its consumer time, then the next cycle.
    const std::int64_t allowed =
        (command[0] == 'f' ? 0 : static_cast<std::int64_t>(r.c.canopen.heartbeat_consumer_ms) * 1'000'000) +
        r.period();
    EXPECT_LE(stop - fault_seen, allowed) << command;
    for (int i = 0; i < 8; ++i) EXPECT_EQ(r.hw->master().last_controlword(i), canopen::kCwQuickStop) << i;
    r.clock.sleep_ns(r.period());  // the SYNC of that write took effect
    for (int i = 0; i < 8; ++i)
      EXPECT_EQ(r.drives.drive(i).velocity_rad_s(), 0.0) << command << " drive " << i;
  }
}

// issue 11: after a fault the backend leaves every drive quick-stopped, disabled, not
// consuming the master heartbeat and pre-operational, wherever the program ends -- here by
// destroying the backend in error (an exception unwinding the run). Before, the master went
// quiet after its quick stops and every drive raised EMCY 0x8130 (heartbeat lost) later.
TEST(FaultExit, TheBackendLeavesEveryDriveDisabledAndQuietAfterAFault) {
  StopRig r(example("socketcan.yaml"));
  r.start();
  std::vector<double> v(8, 0.3);
  for (int k = 0; k < 20; ++k) {
    r.clock.sleep_ns(r.period());
    ASSERT_TRUE(r.hw->read(r.clock.now));
    ASSERT_TRUE(r.hw->write(r.clock.now, v));
  }
  r.drives.command("fault 5 0x3210", r.clock.now);
  r.clock.sleep_ns(r.period());
  EXPECT_FALSE(r.hw->read(r.clock.now));
  EXPECT_FALSE(r.hw->write(r.clock.now, v));  // the fault's cycle: quick stop
  const std::int64_t last_loop_write = r.clock.now;
  r.hw.reset();  // no deactivate(), no safe_stop(): the destructor is the last line of defence
  // SYNC went on at the period across the handover into the stop sequence.
  const auto t = r.syncs();
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i - 1] >= last_loop_write) {
      EXPECT_EQ(t[i] - t[i - 1], r.period()) << i;
    }
  int emcy_8130 = 0;
  canopen::CanFrame f;
  for (int k = 0; k < 3000; ++k) {  // 3 s of the drives alone
    r.clock.sleep_ns(1'000'000);
    while (r.net.endpoint(0).receive(f))
      if (const auto e = canopen::decode_emcy(f); e && e->error_code == 0x8130) ++emcy_8130;
  }
  EXPECT_EQ(emcy_8130, 0);
  for (int i = 0; i < 8; ++i) {
    const auto s = r.drives.drive(i).state();
    EXPECT_TRUE(s == canopen::Cia402State::switch_on_disabled || s == canopen::Cia402State::fault) << i;
    EXPECT_EQ(r.drives.drive(i).nmt(), canopen::NmtState::pre_operational) << i;
    EXPECT_EQ(r.drives.drive(i).velocity_rad_s(), 0.0) << i;
  }
}

// A fault in activate()'s enable loop (a drive that stays in fault): before, activate()
// returned false on the read that saw it, without another write; now that cycle sends quick
// stop to every drive and the stop sequence follows (disable, NMT pre-operational).
TEST(FaultExit, AFaultWhileEnablingQuickStopsAndStopsEveryDrive) {
  StopRig r(example("socketcan.yaml"));
  ASSERT_TRUE(r.hw->configure());
  r.drives.command("fault 2 0x1000", r.clock.now);  // stuck in fault when the master starts
  const std::int64_t t = r.clock.now;
  EXPECT_FALSE(r.hw->activate());
  EXPECT_EQ(r.hw->state(), LifecycleState::error);
  EXPECT_NE(r.hw->fault().text().find("node 2"), std::string::npos) << r.hw->fault().text();
  EXPECT_GT(r.quick_stop_to_all_after(t), 0);
  EXPECT_TRUE(r.hw->master().stopped());
  r.clock.sleep_ns(r.period());
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(r.drives.drive(i).nmt(), canopen::NmtState::pre_operational) << i;
    EXPECT_NE(r.drives.drive(i).state(), canopen::Cia402State::operation_enabled) << i;
  }
}

// safe_stop() from error keeps the error (recover() is still the way out) and runs the
// sequence once; from active it is deactivate().
TEST(FaultExit, SafeStopFromErrorAndFromActive) {
  StopRig r(example("socketcan.yaml"));
  r.start();
  r.hw->request_stop();
  EXPECT_FALSE(r.hw->read(r.clock.now));
  EXPECT_TRUE(r.hw->safe_stop());
  EXPECT_EQ(r.hw->state(), LifecycleState::error);
  EXPECT_TRUE(r.hw->master().stopped());
  ASSERT_TRUE(r.hw->recover() && r.hw->configure() && r.hw->activate()) << r.hw->fault().text();
  EXPECT_TRUE(r.hw->safe_stop());
  EXPECT_EQ(r.hw->state(), LifecycleState::inactive);
  r.clock.sleep_ns(r.period());  // the drives take in the NMT command
  for (int i = 0; i < 8; ++i) EXPECT_EQ(r.drives.drive(i).nmt(), canopen::NmtState::pre_operational) << i;
}

// After a stop sequence the drives no longer watch the master's heartbeat (0x1016:1 = 0):
// activating again from inactive must give it back to them before they are enabled, else a
// master that dies later leaves them at their last velocity.
TEST(FaultExit, ActivateAfterDeactivateRearmsTheDrivesHeartbeatWatch) {
  StopRig r(example("socketcan.yaml"));
  r.start();
  ASSERT_TRUE(r.hw->deactivate());
  for (int i = 0; i < 8; ++i) ASSERT_EQ(r.drives.drive(i).od_value(0x1016, 1), 0u) << i;
  ASSERT_TRUE(r.hw->activate()) << r.hw->fault().text();
  for (int i = 0; i < 8; ++i) {
    EXPECT_NE(r.drives.drive(i).od_value(0x1016, 1), 0u) << i;
    EXPECT_EQ(r.drives.drive(i).state(), canopen::Cia402State::operation_enabled) << i;
  }
}

// A stop sequence whose step timed out (a drive that no longer answers) is no success: the
// stop fails and the fault names the step and the node.
TEST(FaultExit, AStopThatTimedOutFailsNamingTheNode) {
  StopRig r(example("socketcan.yaml"));
  r.start();
  r.drives.command("heartbeat-stop 3", r.clock.now);
  r.drives.command("tpdo-drop 3 -1", r.clock.now);
  EXPECT_FALSE(r.hw->safe_stop());
  EXPECT_NE(r.hw->fault().text().find("stop sequence: 'quick stop to standstill' timed out"),
            std::string::npos)
      << r.hw->fault().text();
  EXPECT_NE(r.hw->fault().text().find("node 3"), std::string::npos) << r.hw->fault().text();
}

// A move whose thread is starved for 60 ms (a loaded machine): before, it caught up with
// back-to-back cycles -- SYNCs the drives could not answer -- and the master latched "TPDO
// missing" (seen in the VM). Now missed periods are skipped, the move goes on.
TEST(MoveDrivesTo, AStarvedThreadSkipsMissedPeriodsInsteadOfABurst) {
  StopRig r(example("socketcan.yaml"));
  r.start();
  struct Starving : Clock {
    explicit Starving(FaultAt& c) : k(c) {}
    std::int64_t now_ns() override { return k.now; }
    void sleep_ns(std::int64_t ns) override {
      if (++sleeps == 20)
        ns += 60'000'000;  // 30 periods late (less than the drives' 100 ms watch of the master)
      k.sleep_ns(ns);
    }
    FaultAt& k;
    int sleeps = 0;
  } starving(r.clock);
  const std::vector<double> target(8, 0.3);
  MoveSettings m;
  m.period_ns = r.period();
  m.max_velocity.fill(1.0);
  std::string error;
  const std::size_t before = r.syncs().size();
  EXPECT_TRUE(move_drives_to(*r.hw, starving, target, m, error)) << error;
  const auto t = r.syncs();
  int bursts = 0;
  for (std::size_t i = before + 1; i < t.size(); ++i) bursts += t[i] - t[i - 1] < r.period() / 2 ? 1 : 0;
  EXPECT_EQ(bursts, 0);
  EXPECT_GT(starving.sleeps, 20);
}

TEST(HalConfig, ErrorPrefixNamesTheLineOfAField) {
  const HalConfig c = parse_hal_config(
      "backend: sim\ncart:\n  wheel_radius: 0.2\n  track: 0.6\ndrives:\n"
      "  - {node_id: 1, coordinate: arm.q1}\n",
      "robot.yaml");
  EXPECT_EQ(c.cart.wheel_radius, 0.2);
  EXPECT_EQ(c.error_prefix("cart.track"), "robot.yaml:4:1: error: field 'cart.track': ");
  EXPECT_EQ(c.error_prefix("drives"), "robot.yaml:5:1: error: field 'drives': ");
  EXPECT_EQ(c.error_prefix("canopen.sync_period_ms"),
            "robot.yaml:1:1: error: field 'canopen.sync_period_ms': ");
  EXPECT_EQ(c.error_prefix("cart.nothing"), "robot.yaml:2:1: error: field 'cart.nothing': ");
}

}  // namespace
