#include <tasc/hal/canopen/protocol.hpp>

namespace tasc::hal::canopen {
namespace {
CanFrame frame(std::uint32_t id, std::uint8_t len) {
  CanFrame f;
  f.id = id;
  f.len = len;
  return f;
}
bool plain(const CanFrame& f) {
  return !f.error && !f.rtr && f.len <= 8;
}
// The node of a frame in [base + 1, base + 127], or 0.
std::uint8_t node_of(const CanFrame& f, std::uint32_t base) {
  if (!plain(f) || f.id <= base || f.id > base + 127) return 0;
  return static_cast<std::uint8_t>(f.id - base);
}
}  // namespace

CanFrame encode_nmt(NmtCommand c, std::uint8_t node) {
  CanFrame f = frame(kNmtId, 2);
  f.data[0] = static_cast<std::uint8_t>(c);
  f.data[1] = node;
  return f;
}

std::optional<NmtMessage> decode_nmt(const CanFrame& f) {
  if (!plain(f) || f.id != kNmtId || f.len != 2 || f.data[1] > 127) return std::nullopt;
  switch (f.data[0]) {
    case 0x01:
    case 0x02:
    case 0x80:
    case 0x81:
    case 0x82: return NmtMessage{static_cast<NmtCommand>(f.data[0]), f.data[1]};
    default: return std::nullopt;
  }
}

CanFrame encode_sync(std::uint32_t cob_id) {
  return frame(cob_id, 0);
}
bool is_sync(const CanFrame& f, std::uint32_t cob_id) {
  return plain(f) && f.id == cob_id && f.len == 0;
}

CanFrame encode_heartbeat(std::uint8_t node, NmtState s) {
  CanFrame f = frame(kHeartbeatBase + node, 1);
  f.data[0] = static_cast<std::uint8_t>(s);
  return f;
}

std::optional<Heartbeat> decode_heartbeat(const CanFrame& f) {
  const std::uint8_t node = node_of(f, kHeartbeatBase);
  if (node == 0 || f.len != 1) return std::nullopt;
  const std::uint8_t s = f.data[0] & 0x7F;  // bit 7 is the (unused) toggle bit
  if (s != 0x00 && s != 0x04 && s != 0x05 && s != 0x7F) return std::nullopt;
  return Heartbeat{node, static_cast<NmtState>(s)};
}

CanFrame encode_emcy(const Emergency& e) {
  CanFrame f = frame(kEmcyBase + e.node, 8);
  put_le(f, 0, 2, e.error_code);
  f.data[2] = e.error_register;
  for (int i = 0; i < 5; ++i)
    f.data[static_cast<std::size_t>(3 + i)] = e.manufacturer[static_cast<std::size_t>(i)];
  return f;
}

std::optional<Emergency> decode_emcy(const CanFrame& f) {
  const std::uint8_t node = node_of(f, kEmcyBase);
  if (node == 0 || f.len != 8) return std::nullopt;
  Emergency e{node, static_cast<std::uint16_t>(get_le(f, 0, 2)), f.data[2], {}};
  for (int i = 0; i < 5; ++i)
    e.manufacturer[static_cast<std::size_t>(i)] = f.data[static_cast<std::size_t>(3 + i)];
  return e;
}

CanFrame encode_sdo(const SdoMessage& m, bool from_server) {
  CanFrame f = frame((from_server ? kSdoTxBase : kSdoRxBase) + m.node, 8);
  const std::uint8_t n = m.size >= 1 && m.size <= 4 ? static_cast<std::uint8_t>(4 - m.size) : 0;
  switch (m.kind) {
    case SdoKind::download_request: f.data[0] = static_cast<std::uint8_t>(0x23 | (n << 2)); break;
    case SdoKind::download_response: f.data[0] = 0x60; break;
    case SdoKind::upload_request: f.data[0] = 0x40; break;
    case SdoKind::upload_response: f.data[0] = static_cast<std::uint8_t>(0x43 | (n << 2)); break;
    case SdoKind::abort: f.data[0] = 0x80; break;
  }
  put_le(f, 1, 2, m.index);
  f.data[3] = m.subindex;
  const bool carries =
      m.kind == SdoKind::download_request || m.kind == SdoKind::upload_response || m.kind == SdoKind::abort;
  if (carries) put_le(f, 4, 4, m.value);
  return f;
}

std::optional<SdoMessage> decode_sdo(const CanFrame& f, bool from_server) {
  const std::uint8_t node = node_of(f, from_server ? kSdoTxBase : kSdoRxBase);
  if (node == 0 || f.len != 8) return std::nullopt;
  SdoMessage m{SdoKind::abort, node, static_cast<std::uint16_t>(get_le(f, 1, 2)), f.data[3], 0, 0};
  const std::uint8_t cs = f.data[0];
  const auto sized = [&](SdoKind k) -> std::optional<SdoMessage> {
    if ((cs & 0x03) != 0x03) return std::nullopt;  // only expedited with the size indicated
    m.kind = k;
    m.size = static_cast<std::uint8_t>(4 - ((cs >> 2) & 0x03));
    const std::uint32_t mask = m.size == 4 ? 0xFFFFFFFFu : ((1u << (8 * m.size)) - 1u);
    m.value = get_le(f, 4, 4) & mask;
    return m;
  };
  if (cs == 0x80) {
    m.kind = SdoKind::abort;
    m.value = get_le(f, 4, 4);
    return m;
  }
  if (from_server) {
    if (cs == 0x60) {
      m.kind = SdoKind::download_response;
      return m;
    }
    if ((cs & 0xF0) == 0x40) return sized(SdoKind::upload_response);
  } else {
    if (cs == 0x40) {
      m.kind = SdoKind::upload_request;
      return m;
    }
    if ((cs & 0xF0) == 0x20) return sized(SdoKind::download_request);
  }
  return std::nullopt;
}

CanFrame encode_rpdo1(std::uint32_t cob_id, const Rpdo1& p) {
  CanFrame f = frame(cob_id, 6);
  put_le(f, 0, 2, p.controlword);
  put_le(f, 2, 4, static_cast<std::uint32_t>(p.target_velocity));
  return f;
}
std::optional<Rpdo1> decode_rpdo1(const CanFrame& f) {
  if (!plain(f) || f.len != 6) return std::nullopt;
  return Rpdo1{static_cast<std::uint16_t>(get_le(f, 0, 2)), static_cast<std::int32_t>(get_le(f, 2, 4))};
}
CanFrame encode_tpdo1(std::uint32_t cob_id, const Tpdo1& p) {
  CanFrame f = frame(cob_id, 6);
  put_le(f, 0, 2, p.statusword);
  put_le(f, 2, 4, static_cast<std::uint32_t>(p.position));
  return f;
}
std::optional<Tpdo1> decode_tpdo1(const CanFrame& f) {
  if (!plain(f) || f.len != 6) return std::nullopt;
  return Tpdo1{static_cast<std::uint16_t>(get_le(f, 0, 2)), static_cast<std::int32_t>(get_le(f, 2, 4))};
}
CanFrame encode_tpdo2(std::uint32_t cob_id, const Tpdo2& p) {
  CanFrame f = frame(cob_id, 5);
  put_le(f, 0, 4, static_cast<std::uint32_t>(p.velocity));
  f.data[4] = static_cast<std::uint8_t>(p.mode_display);
  return f;
}
std::optional<Tpdo2> decode_tpdo2(const CanFrame& f) {
  if (!plain(f) || f.len != 5) return std::nullopt;
  return Tpdo2{static_cast<std::int32_t>(get_le(f, 0, 4)), static_cast<std::int8_t>(f.data[4])};
}

std::optional<BusErrorFlags> decode_error_frame(const CanFrame& f) {
  if (!f.error) return std::nullopt;
  BusErrorFlags e;
  e.bus_off = (f.id & kErrBusOff) != 0;
  e.restarted = (f.id & kErrRestarted) != 0;
  if ((f.id & kErrCrtl) != 0 && f.len >= 2) {
    const std::uint8_t c = f.data[1];
    e.error_passive = (c & (kErrCrtlRxPassive | kErrCrtlTxPassive)) != 0;
    e.warning = (c & (kErrCrtlRxWarning | kErrCrtlTxWarning)) != 0;
    e.back_to_error_active = (c & kErrCrtlActive) != 0;
  }
  return e;
}

CanFrame encode_bus_off_error_frame() {
  CanFrame f = frame(kErrBusOff, 8);
  f.error = true;
  return f;
}

}  // namespace tasc::hal::canopen
