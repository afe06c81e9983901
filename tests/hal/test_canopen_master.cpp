// The CANopen master against simulated CiA 402 drives on an in-memory bus (no socket):
// SDO configuration, bring-up, cyclic motion, every fault reaction within one cycle of
// detection, the explicit reset, NaN commands, and no allocation in the cycle.
#include "hal/master_bring_up.hpp"

#include <gtest/gtest.h>
#include <tasc/hal/canopen/master.hpp>
#include <tasc/hal/canopen/simulated_drive.hpp>
#include <tasc/realtime/allocation_counter.hpp>

#include <cmath>
#include <limits>
#include <vector>

namespace {
using namespace tasc::hal;
using namespace tasc::hal::canopen;

HalConfig cart_config() {
  return load_hal_config(std::string(TASC_SOURCE_DIR) + "/hal/config/socketcan.yaml");
}

// Records what the master sends (RPDOs) for the reaction checks.
class Tap : public CanBus {
 public:
  explicit Tap(CanBus& inner) : inner_(inner) { sent.reserve(1 << 16); }
  bool send(const CanFrame& f) override {
    if (sent.size() < sent.capacity()) sent.push_back(f);
    return inner_.send(f);
  }
  bool receive(CanFrame& f) override { return inner_.receive(f); }
  std::vector<CanFrame> sent;

 private:
  CanBus& inner_;
};

class MasterTest : public ::testing::Test {
 protected:
  MasterTest()
      : config(cart_config()),
        net(2),
        tap(net.endpoint(0)),
        master(config, tap),
        drives(config, net.endpoint(1)),
        period(static_cast<std::int64_t>(config.canopen.sync_period_s * 1e9)),
        velocity(config.drives.size(), 0.0) {
    drives.power_on(now);
  }

  void settle(std::int64_t ns) {  // the drives run while the master waits
    const std::int64_t end = now + ns;
    while (now < end) {
      now += 100'000;
      drives.process(now);
    }
  }
  void cycle() {
    settle(period);
    master.read(now);
    master.write(now, velocity);
  }
  void bring_up() {
    ASSERT_TRUE(tasc::hal::test::bring_up_master(
        master, now, [&](std::int64_t ns) { settle(ns); }, [&] { cycle(); }));
  }
  // Cycles until the master latches a fault; returns the cycles it took (-1: never).
  int cycles_to_fault(int limit) {
    for (int k = 1; k <= limit; ++k) {
      settle(period);
      master.read(now);
      const bool detected = master.fault_latched();
      tap.sent.clear();
      master.write(now, velocity);
      if (detected) return k;
    }
    return -1;
  }
  // Every drive got quick stop with zero velocity in the write just made.
  void expect_quick_stop_to_all() {
    int rpdos = 0;
    for (const auto& f : tap.sent)
      for (const auto& d : config.drives)
        if (f.id == d.rpdo1_cob_id) {
          const auto p = decode_rpdo1(f);
          ASSERT_TRUE(p);
          EXPECT_EQ(p->controlword, kCwQuickStop) << d.name;
          EXPECT_EQ(p->target_velocity, 0) << d.name;
          ++rpdos;
        }
    EXPECT_EQ(rpdos, static_cast<int>(config.drives.size()));
  }
  void expect_stays_stopped(int cycles) {
    for (int k = 0; k < cycles; ++k) {
      tap.sent.clear();
      cycle();
      for (const auto& f : tap.sent)
        if (f.id >= 0x201 && f.id <= 0x27F) {
          const auto p = decode_rpdo1(f);
          ASSERT_TRUE(p);
          EXPECT_EQ(p->target_velocity, 0);
          EXPECT_NE(p->controlword & 0x8F, 0x0F) << "an enable before the reset";
        }
    }
    EXPECT_TRUE(master.fault_latched());
  }
  void reset_and_reenable() {
    for (int i = 0; i < drives.size(); ++i) drives.drive(i).clear_injections();
    master.reset(now);
    for (int k = 0; k < 200 && master.phase() == MasterPhase::enabling; ++k) cycle();
    ASSERT_EQ(master.phase(), MasterPhase::operational) << master.fault().describe();
    for (int i = 0; i < drives.size(); ++i)
      EXPECT_EQ(drives.drive(i).state(), Cia402State::operation_enabled);
  }
  void move() {
    for (std::size_t i = 0; i < velocity.size(); ++i) velocity[i] = 0.2;
  }

  HalConfig config;
  InMemoryCanNetwork net;
  Tap tap;
  CanopenMaster master;
  SimulatedDriveSet drives;
  std::int64_t now = 1'000'000'000;
  std::int64_t period;
  std::vector<double> velocity;
};

TEST_F(MasterTest, SdoConfigurationReachesEveryDrive) {
  bring_up();
  for (int i = 0; i < drives.size(); ++i) {
    const SimulatedDrive& d = drives.drive(i);
    EXPECT_EQ(d.mode(), 9);
    EXPECT_EQ(d.od_value(0x1017, 0), static_cast<std::uint32_t>(config.canopen.heartbeat_producer_ms));
    EXPECT_EQ(d.od_value(0x1016, 1), (127u << 16) | 100u);
    EXPECT_EQ(d.od_value(0x1600, 1), 0x60400010u);
    EXPECT_EQ(d.od_value(0x1600, 2), 0x60FF0020u);
    EXPECT_EQ(d.od_value(0x1A00, 2), 0x60640020u);
    EXPECT_EQ(d.od_value(0x1A01, 1), 0x606C0020u);
    EXPECT_EQ(d.od_value(0x1A01, 2), 0x60610008u);
    EXPECT_EQ(d.od_value(0x1800, 1),
              0x180u + static_cast<std::uint32_t>(d.node()));  // valid, standard COB-ID
    EXPECT_EQ(d.nmt(), NmtState::operational);
    EXPECT_EQ(master.drive(i).mode_display, 9);
  }
}

TEST_F(MasterTest, VelocityCommandsIntegrateIntoPositionsAcrossTheBus) {
  bring_up();
  std::vector<double> start;
  for (int i = 0; i < master.drive_count(); ++i) start.push_back(master.drive(i).position);
  for (std::size_t i = 0; i < velocity.size(); ++i) velocity[i] = 0.1 * static_cast<double>(i + 1) - 0.45;
  for (int k = 0; k < 500; ++k) cycle();  // 1 s
  for (double& v : velocity) v = 0;
  for (int k = 0; k < 3; ++k) cycle();
  for (int i = 0; i < master.drive_count(); ++i) {
    const double expected = 0.1 * (i + 1) - 0.45;
    EXPECT_NEAR(master.drive(i).position - start[static_cast<std::size_t>(i)], expected, 2e-3) << i;
    EXPECT_NEAR(drives.drive(i).position_rad(), master.drive(i).position, 1e-3);
    EXPECT_TRUE(master.drive(i).valid);
  }
}

TEST_F(MasterTest, VelocityIsClampedToTheDriveLimit) {
  bring_up();
  EXPECT_EQ(master.to_counts_per_s(0, 10.0), master.to_counts_per_s(0, 1.0));
  EXPECT_EQ(master.to_counts_per_s(0, -10.0), -master.to_counts_per_s(0, 1.0));
  EXPECT_EQ(master.to_counts_per_s(0, std::nan("")), 0);
  // 4096 counts * 100 / 2 pi per rad: 1 rad/s = 65190 counts/s (rounded)
  EXPECT_EQ(master.to_counts_per_s(0, 1.0),
            static_cast<std::int32_t>(std::lround(4096.0 * 100 / (2 * M_PI))));
}

TEST_F(MasterTest, DriveFaultWithEmcyStopsEveryDriveInTheSameCycle) {
  bring_up();
  move();
  for (int k = 0; k < 10; ++k) cycle();
  drives.by_node(4)->raise_fault(0x2310, now, net.endpoint(1));
  EXPECT_EQ(cycles_to_fault(5), 1);
  expect_quick_stop_to_all();
  EXPECT_EQ(master.fault().kind, FaultKind::emergency);
  EXPECT_EQ(master.fault().node, 4);
  EXPECT_EQ(master.fault().code, 0x2310u);
  EXPECT_EQ(master.fault().error_register, 0x01);
  expect_stays_stopped(30);
  for (int i = 0; i < drives.size(); ++i) EXPECT_EQ(drives.drive(i).velocity_rad_s(), 0.0);
  EXPECT_EQ(drives.by_node(4)->state(), Cia402State::fault);
  reset_and_reenable();
}

TEST_F(MasterTest, FaultStatuswordWithoutEmcyIsADriveFault) {
  bring_up();
  // Drop the EMCY: the fault shows only in the statusword.
  net.set_disconnected(true);
  drives.by_node(2)->raise_fault(0x5530, now, net.endpoint(1));
  net.set_disconnected(false);
  settle(period);  // the next SYNC reports the statusword
  EXPECT_GE(cycles_to_fault(3), 1);
  EXPECT_EQ(master.fault().kind, FaultKind::drive_fault);
  EXPECT_EQ(master.fault().node, 2);
  expect_quick_stop_to_all();
  reset_and_reenable();
}

TEST_F(MasterTest, MissedHeartbeatWithinTheConsumerTime) {
  bring_up();
  move();
  drives.by_node(6)->stop_heartbeat(true);
  const std::int64_t t = now;
  const int k = cycles_to_fault(100);
  ASSERT_GT(k, 0);
  EXPECT_EQ(master.fault().kind, FaultKind::heartbeat_lost);
  EXPECT_EQ(master.fault().node, 6);
  EXPECT_LE(master.fault().detected_ns - t,
            static_cast<std::int64_t>(config.canopen.heartbeat_consumer_ms) * 1'000'000 + period);
  EXPECT_GE(master.fault().detected_ns - t, static_cast<std::int64_t>(config.canopen.heartbeat_consumer_ms -
                                                                      config.canopen.heartbeat_producer_ms) *
                                                1'000'000);
  expect_quick_stop_to_all();
  expect_stays_stopped(10);
  reset_and_reenable();
}

TEST_F(MasterTest, BusOffErrorFrame) {
  bring_up();
  move();
  net.inject(0, encode_bus_off_error_frame());
  EXPECT_EQ(cycles_to_fault(3), 1);
  EXPECT_EQ(master.fault().kind, FaultKind::bus_off);
  EXPECT_EQ(master.fault().node, 0);
  expect_quick_stop_to_all();
  reset_and_reenable();
}

TEST_F(MasterTest, ErrorPassiveIsReportedNotAFault) {
  bring_up();
  CanFrame p;
  p.error = true;
  p.id = kErrCrtl;
  p.len = 8;
  p.data[1] = kErrCrtlRxPassive;
  net.inject(0, p);
  cycle();
  EXPECT_TRUE(master.error_passive());
  EXPECT_FALSE(master.fault_latched());
  p.data[1] = kErrCrtlActive;
  net.inject(0, p);
  cycle();
  EXPECT_FALSE(master.error_passive());
}

TEST_F(MasterTest, MissingTpdoForConfiguredSyncPeriods) {
  bring_up();
  move();
  drives.by_node(8)->drop_tpdos(-1);
  EXPECT_EQ(cycles_to_fault(20), config.canopen.max_missed_tpdo + 1);
  EXPECT_EQ(master.fault().kind, FaultKind::tpdo_missing);
  EXPECT_EQ(master.fault().node, 8);
  expect_quick_stop_to_all();
  reset_and_reenable();
}

TEST_F(MasterTest, TpdosDroppedForFewerPeriodsThanTheLimitAreTolerated) {
  bring_up();
  drives.by_node(8)->drop_tpdos(config.canopen.max_missed_tpdo - 1);
  for (int k = 0; k < 20; ++k) cycle();
  EXPECT_FALSE(master.fault_latched()) << master.fault().describe();
}

TEST_F(MasterTest, DelayedTpdosBeyondTheLimit) {
  bring_up();
  drives.by_node(3)->delay_tpdos((config.canopen.max_missed_tpdo + 3) * period);
  EXPECT_GT(cycles_to_fault(20), 0);
  EXPECT_EQ(master.fault().kind, FaultKind::tpdo_missing);
  EXPECT_EQ(master.fault().node, 3);
  expect_quick_stop_to_all();
  reset_and_reenable();
}

TEST_F(MasterTest, NonFiniteCommandNeverReachesADrive) {
  bring_up();
  velocity[2] = std::numeric_limits<double>::quiet_NaN();
  tap.sent.clear();
  settle(period);
  master.read(now);
  master.write(now, velocity);
  EXPECT_EQ(master.fault().kind, FaultKind::invalid_command);
  EXPECT_EQ(master.fault().node, 3);
  expect_quick_stop_to_all();
}

TEST_F(MasterTest, ReEnablingNeedsAnExplicitReset) {
  bring_up();
  drives.by_node(5)->raise_fault(0x3210, now, net.endpoint(1));
  ASSERT_GT(cycles_to_fault(5), 0);
  // The fault is gone from the drive side, but nothing is enabled without reset().
  for (int k = 0; k < 50; ++k) cycle();
  EXPECT_EQ(master.phase(), MasterPhase::fault);
  for (int i = 0; i < drives.size(); ++i) EXPECT_NE(drives.drive(i).state(), Cia402State::operation_enabled);
  reset_and_reenable();
  EXPECT_EQ(drives.by_node(5)->last_emcy(), 0);  // "error reset" EMCY after the fault reset
}

TEST_F(MasterTest, DriveRebootIsAnNmtFault) {
  bring_up();
  net.endpoint(1).send(encode_heartbeat(7, NmtState::boot_up));
  EXPECT_EQ(cycles_to_fault(2), 1);
  EXPECT_EQ(master.fault().kind, FaultKind::nmt_state);
  EXPECT_EQ(master.fault().node, 7);
}

TEST_F(MasterTest, SdoAbortFailsTheConfiguration) {
  // A node that answers every write with an abort.
  HalConfig c = config;
  InMemoryCanNetwork n2(2);
  CanopenMaster m(c, n2.endpoint(0));
  m.configure(0);
  CanFrame f;
  int answered = 0;
  while (n2.endpoint(1).receive(f))
    if (const auto s = decode_sdo(f, false)) {
      n2.endpoint(1).send(
          encode_sdo({SdoKind::abort, s->node, s->index, s->subindex, kSdoAbortNoObject, 0}, true));
      ++answered;
    }
  m.read(1000);
  EXPECT_EQ(answered, static_cast<int>(c.drives.size()));
  EXPECT_EQ(m.phase(), MasterPhase::fault);
  EXPECT_EQ(m.fault().kind, FaultKind::sdo_failed);
  EXPECT_EQ(m.fault().code, kSdoAbortNoObject);
}

TEST_F(MasterTest, SdoTimeoutAfterRetries) {
  InMemoryCanNetwork n2(2);  // nobody answers
  CanopenMaster m(config, n2.endpoint(0));
  m.configure(0);
  std::int64_t t = 0;
  for (int k = 0; k < 1000 && m.phase() == MasterPhase::configuring; ++k) m.read(t += 1'000'000);
  EXPECT_EQ(m.fault().kind, FaultKind::sdo_failed);
  EXPECT_EQ(m.fault().code, kSdoAbortTimeout);
  const std::int64_t expected =
      static_cast<std::int64_t>(config.canopen.sdo_timeout_ms) * (config.canopen.sdo_retries + 1);
  EXPECT_NEAR(static_cast<double>(m.fault().detected_ns) * 1e-6, static_cast<double>(expected), 3.0);
}

TEST_F(MasterTest, EnableTimeoutWhenADriveNeverEnables) {
  master.configure(now);
  for (int k = 0; k < 1000 && master.phase() == MasterPhase::configuring; ++k) {
    settle(100'000);
    master.read(now);
  }
  ASSERT_EQ(master.phase(), MasterPhase::configured);
  drives.by_node(1)->raise_fault(0x1000, now, net.endpoint(1));  // stuck in fault
  CanFrame f;
  while (net.endpoint(0).receive(f)) {
  }  // the master misses the EMCY (it was sent before start)
  master.start(now, /*reset_faults=*/true);
  master.read(now);
  // reset_faults: the drive gets fault resets and comes up.
  for (int k = 0; k < 100 && master.phase() == MasterPhase::enabling; ++k) cycle();
  EXPECT_EQ(master.phase(), MasterPhase::operational) << master.fault().describe();
}

TEST_F(MasterTest, PositionUnwrapsAcrossInt32) {
  bring_up();
  // Put drive 0 just below the int32 wrap: 2^31 counts.
  const double cpr = config.drives[0].counts_per_rad();
  drives.drive(0).set_position_rad((2147483647.0 - 1000.0) / cpr);
  cycle();
  cycle();
  const double before = master.drive(0).position;
  velocity[0] = 1.0;  // 65190 counts/s: crosses the wrap within a few cycles
  for (int k = 0; k < 50; ++k) cycle();
  EXPECT_GT(master.drive(0).position, before + 0.09);
  EXPECT_LT(master.drive(0).position, before + 0.11);
}

TEST_F(MasterTest, TheCycleDoesNotAllocate) {
  bring_up();
  move();
  tap.sent.reserve(tap.sent.size() + 100000);
  tasc::realtime::AllocationCounts n;
  {
    tasc::realtime::AllocationGuard guard;
    for (int k = 0; k < 200; ++k) {
      now += period;
      master.read(now);
      master.write(now, velocity);
    }
    n = guard.counts();
  }
  EXPECT_EQ(n.allocations, 0);
  EXPECT_TRUE(master.fault_latched());  // the drives were not run: the master noticed (no TPDO)
}

// ----- issue 11: the master heartbeat's period, the stop sequence ----------------------------

// Cycles whose times jitter by 0, 0.6 and 0.3 ms (a loop on an absolute schedule wakes up a
// little late, by varying amounts). The master's heartbeat must still come every
// master_heartbeat_ms: before, `now - last >= period` slipped a whole cycle whenever a
// cycle woke up earlier than the one that last sent it.
TEST_F(MasterTest, MasterHeartbeatKeepsItsPeriodUnderCycleJitter) {
  bring_up();
  const std::int64_t base = now + period, jitter[3] = {0, 600'000, 300'000};
  const int cycles = 2000;  // 4 s
  std::vector<std::int64_t> sent;
  const std::uint32_t hb_id = kHeartbeatBase + static_cast<std::uint32_t>(config.canopen.master_node_id);
  for (int k = 0; k < cycles; ++k) {
    settle(base + k * period + jitter[k % 3] - now);
    master.read(now);
    tap.sent.clear();
    master.write(now, velocity);
    for (const auto& f : tap.sent)
      if (f.id == hb_id) sent.push_back(now);
  }
  ASSERT_FALSE(master.fault_latched()) << master.fault().describe();
  const std::int64_t hb = static_cast<std::int64_t>(config.canopen.master_heartbeat_ms) * 1'000'000;
  // One per period: 4 s / 20 ms.
  EXPECT_NEAR(static_cast<double>(sent.size()), static_cast<double>(cycles * period / hb), 1.0);
  std::int64_t worst = 0;
  for (std::size_t i = 1; i < sent.size(); ++i) worst = std::max(worst, std::abs(sent[i] - sent[i - 1] - hb));
  EXPECT_LE(worst, 600'000) << "an interval off by more than the jitter";  // never a whole cycle (2 ms)
}

// What the master sends from shutdown() on, per write: RPDO controlwords, SYNCs, SDOs, NMT.
struct StopRecord {
  std::vector<std::uint16_t> controlwords;  // of every RPDO, in order
  int syncs = 0, heartbeats = 0, consumer_off = 0, writes = 0, quiet_writes = 0;
  std::vector<NmtMessage> nmt;
};

class StopTest : public MasterTest {
 protected:
  StopRecord run_stop(int limit = 1000) {
    StopRecord r;
    master.shutdown(now);
    for (int k = 0; k < limit && master.stopping(); ++k) {
      tap.sent.clear();
      cycle();
      ++r.writes;
      collect(r);
    }
    for (int k = 0; k < 10; ++k) {  // after the NMT command: silence
      tap.sent.clear();
      cycle();
      r.quiet_writes += tap.sent.empty() ? 1 : 0;
    }
    return r;
  }
  void collect(StopRecord& r) {
    for (const auto& f : tap.sent) {
      if (const auto n = decode_nmt(f)) r.nmt.push_back(*n);
      if (is_sync(f, config.canopen.sync_cob_id)) ++r.syncs;
      if (f.id == kHeartbeatBase + static_cast<std::uint32_t>(config.canopen.master_node_id)) ++r.heartbeats;
      if (const auto m = decode_sdo(f, false); m && m->index == 0x1016 && m->subindex == 1 && m->value == 0)
        ++r.consumer_off;
      for (const auto& d : config.drives)
        if (f.id == d.rpdo1_cob_id) r.controlwords.push_back(decode_rpdo1(f)->controlword);
    }
  }
  // The drives run on alone for 3 s: no drive may raise EMCY 0x8130 (heartbeat lost).
  int emcy_8130_after(std::int64_t ns) {
    int n = 0;
    const std::int64_t end = now + ns;
    CanFrame f;
    while (now < end) {
      settle(1'000'000);
      while (net.endpoint(0).receive(f))
        if (const auto e = decode_emcy(f); e && e->error_code == 0x8130) ++n;
    }
    return n;
  }
  void expect_sequence(const StopRecord& r, NmtCommand exit) {
    const std::size_t n = config.drives.size();
    ASSERT_GE(r.controlwords.size(), 2 * n);
    // Quick stop to every drive, then disable voltage to every drive, nothing else.
    std::size_t k = 0;
    while (k < r.controlwords.size() && r.controlwords[k] == kCwQuickStop) ++k;
    EXPECT_GE(k, n);
    EXPECT_EQ(k % n, 0u);
    for (; k < r.controlwords.size(); ++k) EXPECT_EQ(r.controlwords[k], kCwDisableVoltage) << k;
    EXPECT_EQ(r.syncs, r.writes - 1);  // SYNC with every write but the one that ended it
    EXPECT_GE(r.heartbeats, r.writes / 10 - 1);
    EXPECT_EQ(r.consumer_off, static_cast<int>(n));
    ASSERT_EQ(r.nmt.size(), 1u);
    EXPECT_EQ(r.nmt[0].command, exit);
    EXPECT_EQ(r.nmt[0].node, 0);
    EXPECT_EQ(r.quiet_writes, 10);
    EXPECT_TRUE(master.stopped());
    for (int i = 0; i < drives.size(); ++i) {
      EXPECT_EQ(drives.drive(i).velocity_rad_s(), 0.0) << i;
      EXPECT_EQ(drives.drive(i).od_value(0x1016, 1), 0u) << i;
      const Cia402State s = drives.drive(i).state();
      EXPECT_TRUE(s == Cia402State::switch_on_disabled || s == Cia402State::fault)
          << i << " " << to_string(s);
    }
  }
};

TEST_F(StopTest, AfterALoopFaultQuickStopThenDisableThenConsumersOffThenNmt) {
  bring_up();
  move();
  for (int k = 0; k < 10; ++k) cycle();
  drives.by_node(4)->raise_fault(0x2310, now, net.endpoint(1));
  ASSERT_EQ(cycles_to_fault(5), 1);
  expect_quick_stop_to_all();
  const StopRecord r = run_stop();
  expect_sequence(r, NmtCommand::enter_pre_operational);
  EXPECT_LT(r.writes, 20);                               // the simulated drives answer at once: a few cycles
  EXPECT_EQ(master.fault().kind, FaultKind::emergency);  // the cause stays reported
  for (int i = 0; i < drives.size(); ++i) EXPECT_EQ(drives.drive(i).nmt(), NmtState::pre_operational);
  EXPECT_EQ(emcy_8130_after(3'000'000'000), 0);
}

TEST_F(StopTest, NormalStopEndsInTheConfiguredNmtState) {
  for (const auto& [exit, cmd] : {std::pair{ExitNmt::stopped, NmtCommand::stop},
                                  std::pair{ExitNmt::reset_communication, NmtCommand::reset_communication}}) {
    config.canopen.on_exit_nmt = exit;
    InMemoryCanNetwork n2(2);
    Tap t2(n2.endpoint(0));
    CanopenMaster m2(config, t2);
    SimulatedDriveSet d2(config, n2.endpoint(1));
    d2.power_on(now);
    const auto run = [&](std::int64_t ns) {
      for (const std::int64_t end = now + ns; now < end;) d2.process(now += 100'000);
    };
    m2.configure(now);
    for (int k = 0; k < 1000 && m2.phase() == MasterPhase::configuring; ++k) run(100'000), m2.read(now);
    m2.start(now);
    for (int k = 0; k < 200 && m2.phase() != MasterPhase::operational; ++k)
      run(period), m2.read(now), m2.write(now, velocity);
    ASSERT_EQ(m2.phase(), MasterPhase::operational);
    m2.shutdown(now);
    for (int k = 0; k < 1000 && m2.stopping(); ++k) run(period), m2.read(now), m2.write(now, velocity);
    ASSERT_TRUE(m2.stopped());
    ASSERT_FALSE(t2.sent.empty());
    const auto last = decode_nmt(t2.sent.back());
    ASSERT_TRUE(last) << to_string(exit);
    EXPECT_EQ(last->command, cmd);
    // No drive raises heartbeat loss once the master is quiet.
    run(3'000'000'000);
    for (int i = 0; i < d2.size(); ++i) {
      EXPECT_EQ(d2.drive(i).nmt(), exit == ExitNmt::stopped ? NmtState::stopped : NmtState::pre_operational);
      EXPECT_EQ(d2.drive(i).od_value(0x1016, 1), 0u);
      EXPECT_NE(d2.drive(i).last_emcy(), 0x8130) << to_string(exit);
      EXPECT_EQ(d2.drive(i).state(), Cia402State::switch_on_disabled);
    }
  }
}

TEST_F(StopTest, ADriveThatNoLongerAnswersDoesNotHoldTheSequenceUp) {
  bring_up();
  drives.by_node(6)->stop_heartbeat(true);
  drives.by_node(6)->drop_tpdos(-1);
  const std::int64_t t = now;
  const StopRecord r = run_stop();
  EXPECT_TRUE(master.stopped());
  ASSERT_EQ(r.nmt.size(), 1u);
  // At most stop_timeout_ms per step (quick stop, disable), and the SDOs are answered.
  EXPECT_LE(
      now - t,
      2 * (static_cast<std::int64_t>(config.canopen.stop_timeout_ms) * 1'000'000 + 2 * period) + 11 * period);
}

TEST_F(StopTest, DisableVoltageOnlyAtStandstill) {
  // "Quick stop active" means braking: power off before standstill lets a joint coast (or
  // an arm drop). Drives on a 2 rad/s^2 ramp from 0.5 rad/s need 0.25 s to stop.
  bring_up();
  for (int i = 0; i < drives.size(); ++i) drives.drive(i).set_quick_stop_deceleration(2.0);
  std::fill(velocity.begin(), velocity.end(), 0.5);
  for (int k = 0; k < 20; ++k) cycle();
  ASSERT_GT(drives.drive(0).velocity_rad_s(), 0.4);
  master.shutdown(now);
  int disables_while_moving = 0, quick_stop_cycles = 0;
  for (int k = 0; k < 1000 && master.stopping(); ++k) {
    tap.sent.clear();
    cycle();
    for (const auto& f : tap.sent)
      for (int i = 0; i < drives.size(); ++i)
        if (f.id == config.drives[static_cast<std::size_t>(i)].rpdo1_cob_id) {
          const auto cw = decode_rpdo1(f)->controlword;
          if (cw == kCwQuickStop && i == 0) ++quick_stop_cycles;
          if (cw == kCwDisableVoltage &&
              std::abs(drives.drive(i).velocity_rad_s()) > 0.01 * config.drives[0].max_velocity)
            ++disables_while_moving;
        }
  }
  EXPECT_TRUE(master.stopped());
  EXPECT_EQ(master.stop_timeout_node(), 0) << "the ramp is shorter than the stop timeout";
  EXPECT_EQ(disables_while_moving, 0);
  EXPECT_GE(quick_stop_cycles * period, 200'000'000) << "quick stop held until the drives stood still";
  for (int i = 0; i < drives.size(); ++i) EXPECT_EQ(drives.drive(i).velocity_rad_s(), 0.0) << i;
}

TEST_F(StopTest, AStepThatTimesOutIsReportedWithItsNode) {
  bring_up();
  drives.by_node(6)->stop_heartbeat(true);
  drives.by_node(6)->drop_tpdos(-1);
  run_stop();
  EXPECT_TRUE(master.stopped());
  EXPECT_EQ(master.stop_timeout_node(), 6);
  EXPECT_EQ(master.stop_timeout_step(), CanopenMaster::StopStep::quick_stop);
  EXPECT_STREQ(to_string(master.stop_timeout_step()), "quick stop to standstill");
}

TEST_F(StopTest, BeforeStartOnlyTheNmtCommand) {
  master.configure(now);
  for (int k = 0; k < 1000 && master.phase() == MasterPhase::configuring; ++k)
    settle(100'000), master.read(now);
  tap.sent.clear();
  master.shutdown(now);
  EXPECT_TRUE(master.stopped());
  ASSERT_EQ(tap.sent.size(), 1u);
  EXPECT_EQ(decode_nmt(tap.sent[0])->command, NmtCommand::enter_pre_operational);
  master.write(now, velocity);
  EXPECT_EQ(tap.sent.size(), 1u);
}

}  // namespace
