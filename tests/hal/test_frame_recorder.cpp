// The HIL frame checks must fail on bad records, not only pass on good ones.
#include <gtest/gtest.h>
#include <tasc/hal/canopen/cia402.hpp>
#include <tasc/hal/canopen/frame_recorder.hpp>
#include <tasc/hal/canopen/protocol.hpp>

namespace {
using namespace tasc::hal;
using namespace tasc::hal::canopen;

HalConfig two() {
  return parse_hal_config("backend: socketcan\ndrives:\n  - {node_id: 1}\n  - {node_id: 2}\n", "t");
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

}  // namespace
