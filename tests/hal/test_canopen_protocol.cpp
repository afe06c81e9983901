// CANopen codecs without a socket: NMT, SYNC, heartbeat, EMCY, SDO expedited, the three
// PDOs, error frames; every decoder rejects wrong identifiers and lengths.
#include <gtest/gtest.h>
#include <tasc/hal/canopen/protocol.hpp>

namespace {
using namespace tasc::hal::canopen;

TEST(Nmt, EncodesCommandAndNode) {
  const CanFrame f = encode_nmt(NmtCommand::start, 5);
  EXPECT_EQ(f.id, 0x000u);
  ASSERT_EQ(f.len, 2);
  EXPECT_EQ(f.data[0], 0x01);
  EXPECT_EQ(f.data[1], 5);
  for (auto c : {NmtCommand::start, NmtCommand::stop, NmtCommand::enter_pre_operational,
                 NmtCommand::reset_node, NmtCommand::reset_communication}) {
    const auto m = decode_nmt(encode_nmt(c, 0));
    ASSERT_TRUE(m);
    EXPECT_EQ(m->command, c);
    EXPECT_EQ(m->node, 0);
  }
  CanFrame bad = f;
  bad.data[0] = 0x03;
  EXPECT_FALSE(decode_nmt(bad));
  bad = f;
  bad.len = 1;
  EXPECT_FALSE(decode_nmt(bad));
  bad = f;
  bad.data[1] = 200;
  EXPECT_FALSE(decode_nmt(bad));
}

TEST(Sync, IsAnEmptyFrameOnItsCobId) {
  EXPECT_TRUE(is_sync(encode_sync()));
  EXPECT_TRUE(is_sync(encode_sync(0x81), 0x81));
  EXPECT_FALSE(is_sync(encode_sync(0x81)));
  CanFrame f = encode_sync();
  f.len = 1;
  EXPECT_FALSE(is_sync(f));
}

TEST(Heartbeat, RoundTripAndRejects) {
  const CanFrame f = encode_heartbeat(7, NmtState::operational);
  EXPECT_EQ(f.id, 0x707u);
  const auto h = decode_heartbeat(f);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->node, 7);
  EXPECT_EQ(h->state, NmtState::operational);
  CanFrame bad = f;
  bad.data[0] = 0x33;
  EXPECT_FALSE(decode_heartbeat(bad));
  bad = f;
  bad.id = 0x700;  // node 0
  EXPECT_FALSE(decode_heartbeat(bad));
  bad = f;
  bad.id = 0x780;
  EXPECT_FALSE(decode_heartbeat(bad));
  bad = f;
  bad.rtr = true;
  EXPECT_FALSE(decode_heartbeat(bad));
}

TEST(Emcy, DecodesCodeRegisterAndNode) {
  const CanFrame f = encode_emcy({3, 0x2310, 0x03, {1, 2, 3, 4, 5}});
  EXPECT_EQ(f.id, 0x083u);
  EXPECT_EQ(f.data[0], 0x10);  // little endian
  EXPECT_EQ(f.data[1], 0x23);
  const auto e = decode_emcy(f);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->node, 3);
  EXPECT_EQ(e->error_code, 0x2310);
  EXPECT_EQ(e->error_register, 0x03);
  EXPECT_EQ(e->manufacturer[4], 5);
  CanFrame bad = f;
  bad.len = 7;
  EXPECT_FALSE(decode_emcy(bad));
  EXPECT_FALSE(decode_emcy(encode_sync()));  // 0x080 is SYNC, not an EMCY of node 0
}

TEST(Sdo, ExpeditedDownloadRequestAndResponse) {
  const SdoMessage w{SdoKind::download_request, 4, 0x6060, 0, 9, 1};
  const CanFrame f = encode_sdo(w, false);
  EXPECT_EQ(f.id, 0x604u);
  EXPECT_EQ(f.data[0], 0x2F);  // expedited, size indicated, 1 byte
  EXPECT_EQ(f.data[1], 0x60);
  EXPECT_EQ(f.data[2], 0x60);
  EXPECT_EQ(f.data[4], 9);
  const auto m = decode_sdo(f, false);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->kind, SdoKind::download_request);
  EXPECT_EQ(m->index, 0x6060);
  EXPECT_EQ(m->size, 1);
  EXPECT_EQ(m->value, 9u);
  EXPECT_EQ(encode_sdo({SdoKind::download_request, 4, 0x1017, 0, 20, 2}, false).data[0], 0x2B);
  EXPECT_EQ(encode_sdo({SdoKind::download_request, 4, 0x1400, 1, 0x80000204, 4}, false).data[0], 0x23);
  const CanFrame r = encode_sdo({SdoKind::download_response, 4, 0x6060, 0, 0, 0}, true);
  EXPECT_EQ(r.id, 0x584u);
  EXPECT_EQ(r.data[0], 0x60);
  const auto rm = decode_sdo(r, true);
  ASSERT_TRUE(rm);
  EXPECT_EQ(rm->kind, SdoKind::download_response);
  EXPECT_FALSE(decode_sdo(r, false));  // a response is not on the request COB-ID
}

TEST(Sdo, UploadAndAbort) {
  const auto q = decode_sdo(encode_sdo({SdoKind::upload_request, 2, 0x1000, 0, 0, 0}, false), false);
  ASSERT_TRUE(q);
  EXPECT_EQ(q->kind, SdoKind::upload_request);
  const CanFrame up = encode_sdo({SdoKind::upload_response, 2, 0x1000, 0, 0x00020192, 4}, true);
  EXPECT_EQ(up.data[0], 0x43);
  const auto u = decode_sdo(up, true);
  ASSERT_TRUE(u);
  EXPECT_EQ(u->value, 0x00020192u);
  CanFrame two = encode_sdo({SdoKind::upload_response, 2, 0x6041, 0, 0xFFFF, 2}, true);
  two.data[6] = 0xAA;  // garbage beyond the indicated size is masked
  EXPECT_EQ(decode_sdo(two, true)->value, 0xFFFFu);
  const auto a = decode_sdo(encode_sdo({SdoKind::abort, 2, 0x6060, 0, kSdoAbortValueRange, 0}, true), true);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->kind, SdoKind::abort);
  EXPECT_EQ(a->value, kSdoAbortValueRange);
  CanFrame seg = up;
  seg.data[0] = 0x41;  // segmented upload: not supported
  EXPECT_FALSE(decode_sdo(seg, true));
  CanFrame shortf = up;
  shortf.len = 4;
  EXPECT_FALSE(decode_sdo(shortf, true));
}

TEST(Pdo, Rpdo1Is48BitsControlwordAndTargetVelocity) {
  const CanFrame f = encode_rpdo1(0x201, {0x000F, -123456});
  EXPECT_EQ(f.id, 0x201u);
  ASSERT_EQ(f.len, 6);
  EXPECT_EQ(f.data[0], 0x0F);
  EXPECT_EQ(f.data[1], 0x00);
  const auto p = decode_rpdo1(f);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->controlword, 0x000F);
  EXPECT_EQ(p->target_velocity, -123456);
  CanFrame bad = f;
  bad.len = 8;
  EXPECT_FALSE(decode_rpdo1(bad));
}

TEST(Pdo, Tpdo1AndTpdo2) {
  const auto t1 = decode_tpdo1(encode_tpdo1(0x181, {0x0237, INT32_MIN}));
  ASSERT_TRUE(t1);
  EXPECT_EQ(t1->statusword, 0x0237);
  EXPECT_EQ(t1->position, INT32_MIN);
  const CanFrame f2 = encode_tpdo2(0x281, {-5000, 9});
  ASSERT_EQ(f2.len, 5);  // 0x606C (32) + 0x6061 (8)
  const auto t2 = decode_tpdo2(f2);
  ASSERT_TRUE(t2);
  EXPECT_EQ(t2->velocity, -5000);
  EXPECT_EQ(t2->mode_display, 9);
  CanFrame bad = f2;
  bad.error = true;
  EXPECT_FALSE(decode_tpdo2(bad));
}

TEST(ErrorFrames, BusOffAndErrorPassive) {
  EXPECT_FALSE(decode_error_frame(encode_sync()));
  const auto b = decode_error_frame(encode_bus_off_error_frame());
  ASSERT_TRUE(b);
  EXPECT_TRUE(b->bus_off);
  EXPECT_FALSE(b->error_passive);
  CanFrame p;
  p.error = true;
  p.id = kErrCrtl;
  p.len = 8;
  p.data[1] = kErrCrtlTxPassive;
  const auto e = decode_error_frame(p);
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->error_passive);
  EXPECT_FALSE(e->bus_off);
  p.data[1] = kErrCrtlRxWarning;
  EXPECT_TRUE(decode_error_frame(p)->warning);
  EXPECT_FALSE(decode_error_frame(p)->error_passive);
}

}  // namespace
