// The HIL frame checks must fail on bad records, not only pass on good ones.
#include <gtest/gtest.h>
#include <tasc/hal/canopen/cia402.hpp>
#include <tasc/hal/canopen/frame_recorder.hpp>
#include <tasc/hal/canopen/protocol.hpp>

namespace {
using namespace tasc::hal;
using namespace tasc::hal::canopen;

HalConfig two() {
  return parse_hal_config(
      "backend: socketcan\ndrives:\n  - {node_id: 1, coordinate: q1}\n  - {node_id: 2, coordinate: q2}\n",
      "t");
}
RecordedFrame m(std::int64_t t, const CanFrame& f) {
  return {t, f, true};
}
RecordedFrame d(std::int64_t t, const CanFrame& f) {
  return {t, f, false};
}

TEST(FrameChecks, PdoBeforeNmtStartFails) {
  const HalConfig c = two();
  std::vector<RecordedFrame> r{m(0, encode_rpdo1(0x201, {0x06, 0})), m(1, encode_nmt(NmtCommand::start, 0))};
  EXPECT_FALSE(check_nmt_start_before_pdo(r, c).ok);
  std::swap(r[0], r[1]);
  EXPECT_TRUE(check_nmt_start_before_pdo(r, c).ok);
}

TEST(FrameChecks, SyncJitterFails) {
  const HalConfig c = two();  // 2 ms
  std::vector<RecordedFrame> r;
  for (int k = 0; k < 100; ++k) r.push_back(m(k * 2'000'000, encode_sync()));
  EXPECT_TRUE(check_sync_period(r, c, 0.5, 0.0).ok);
  r[50].t_ns += 1'500'000;  // one late SYNC
  EXPECT_FALSE(check_sync_period(r, c, 0.5, 0.0).ok);
  EXPECT_TRUE(check_sync_period(r, c, 0.5, 0.05).ok);
  std::vector<RecordedFrame> slow;
  for (int k = 0; k < 100; ++k) slow.push_back(m(k * 2'200'000, encode_sync()));
  EXPECT_FALSE(check_sync_period(slow, c, 0.5, 0.0).ok);  // mean 10 % off
}

TEST(FrameChecks, MotionBeforeEnableFails) {
  const HalConfig c = two();
  const auto enabled = encode_tpdo1(0x181, {statusword_for(Cia402State::operation_enabled), 0});
  std::vector<RecordedFrame> good{m(0, encode_rpdo1(0x201, {0x06, 0})), m(1, encode_rpdo1(0x201, {0x07, 0})),
                                  m(2, encode_rpdo1(0x201, {0x0F, 0})), d(3, enabled),
                                  m(4, encode_rpdo1(0x201, {0x0F, 100}))};
  auto res = check_enable_sequences(good, c);
  EXPECT_TRUE(res[0].ok) << res[0].detail;
  EXPECT_TRUE(res[1].ok) << res[1].detail;
  EXPECT_FALSE(res[2].ok);  // drive 2 never got its sequence
  auto early = good;
  std::swap(early[3], early[4]);  // motion before the drive reported enabled
  res = check_enable_sequences(early, c);
  EXPECT_TRUE(res[0].ok);
  EXPECT_FALSE(res[1].ok);
  std::vector<RecordedFrame> skipped{m(0, encode_rpdo1(0x201, {0x06, 0})),
                                     m(2, encode_rpdo1(0x201, {0x0F, 0})), d(3, enabled),
                                     m(4, encode_rpdo1(0x201, {0x0F, 100}))};
  EXPECT_FALSE(check_enable_sequences(skipped, c)[0].ok);
}

TEST(FrameChecks, FaultReaction) {
  const HalConfig c = two();
  std::vector<RecordedFrame> r{m(0, encode_rpdo1(0x201, {0x0F, 100})), m(0, encode_rpdo1(0x202, {0x0F, 100})),
                               m(2, encode_rpdo1(0x201, {0x02, 0})),   m(2, encode_rpdo1(0x202, {0x02, 0})),
                               m(4, encode_rpdo1(0x201, {0x02, 0})),   m(4, encode_rpdo1(0x202, {0x02, 0}))};
  EXPECT_TRUE(check_fault_reaction(r, c, "x", 1, 5, 10).ok);
  EXPECT_FALSE(check_fault_reaction(r, c, "x", 1, 0, 10).ok);  // too late for a zero deadline
  r.push_back(m(6, encode_rpdo1(0x202, {0x0F, 0})));           // an enable before the reset
  EXPECT_FALSE(check_fault_reaction(r, c, "x", 1, 5, 10).ok);
  EXPECT_TRUE(check_fault_reaction(r, c, "x", 1, 5, 6).ok);  // ... but the reset was at 6
  std::vector<RecordedFrame> none{m(2, encode_rpdo1(0x201, {0x02, 0}))};
  EXPECT_FALSE(check_fault_reaction(none, c, "x", 1, 5, 10).ok);  // drive 2 was never stopped
}

// issue 11's HIL checks (tasc-simcart --record).
TEST(FrameChecks, StopSequence) {
  const HalConfig c = two();
  const auto rpdo = [](std::int64_t t, std::uint32_t id, std::uint16_t cw) {
    return m(t, encode_rpdo1(id, {cw, 0}));
  };
  std::vector<RecordedFrame> r{m(0, encode_rpdo1(0x201, {0x0F, 100})),
                               m(0, encode_rpdo1(0x202, {0x0F, 100})),
                               d(1, encode_emcy({1, 0x2310, 1, {}})),
                               rpdo(2, 0x201, 0x02),
                               rpdo(2, 0x202, 0x02),
                               rpdo(4, 0x201, 0x00),
                               rpdo(4, 0x202, 0x00),
                               m(6, encode_nmt(NmtCommand::enter_pre_operational, 0))};
  const auto ok = check_stop_sequence(r, c, "x", 1, 5);
  EXPECT_TRUE(ok.ok) << ok.detail;
  // The master of issue 11: quick stops, then silence (no disable, no NMT).
  const std::vector<RecordedFrame> quiet(r.begin(), r.begin() + 5);
  EXPECT_FALSE(check_stop_sequence(quiet, c, "x", 1, 5).ok);
  auto no_nmt = r;
  no_nmt.pop_back();
  EXPECT_FALSE(check_stop_sequence(no_nmt, c, "x", 1, 5).ok);
  auto wrong = r;
  wrong.back() = m(6, encode_nmt(NmtCommand::stop, 0));  // not canopen.on_exit_nmt
  EXPECT_FALSE(check_stop_sequence(wrong, c, "x", 1, 5).ok);
  auto after = r;
  after.push_back(m(8, encode_sync()));  // the master goes on after its NMT command
  EXPECT_FALSE(check_stop_sequence(after, c, "x", 1, 5).ok);
  auto lost = r;
  lost.push_back(d(1000, encode_emcy({2, 0x8130, 0x11, {}})));  // a drive still watching
  const auto l = check_stop_sequence(lost, c, "x", 1, 5);
  EXPECT_FALSE(l.ok);
  EXPECT_NE(l.detail.find("0x8130"), std::string::npos) << l.detail;
  EXPECT_FALSE(check_stop_sequence(r, c, "x", 1, 0).ok);  // the quick stop too late
}

TEST(FrameChecks, MasterHeartbeatPeriodAndSyncGap) {
  const HalConfig c = two();  // master 127, 20 ms heartbeat, 2 ms SYNC
  std::vector<RecordedFrame> r;
  for (int k = 0; k < 50; ++k) r.push_back(m(k * 20'000'000, encode_heartbeat(127, NmtState::operational)));
  EXPECT_TRUE(check_master_heartbeat_period(r, c, 0.03).ok);
  std::vector<RecordedFrame> slow;  // 60 ms medians for 50 ms (issue 11) scaled: 24 ms for 20
  for (int k = 0; k < 50; ++k)
    slow.push_back(m(k * 24'000'000, encode_heartbeat(127, NmtState::operational)));
  EXPECT_FALSE(check_master_heartbeat_period(slow, c, 0.03).ok);
  std::vector<RecordedFrame> s;
  for (int k = 0; k < 50; ++k) s.push_back(m(k * 2'000'000 + (k >= 25 ? 150'000'000 : 0), encode_sync()));
  EXPECT_FALSE(check_max_sync_gap(s, c, 100'000'000).ok);
  EXPECT_TRUE(check_max_sync_gap(s, c, 160'000'000).ok);
}

}  // namespace
