// CANopen (CiA 301) codecs for the subset real drives need: NMT, SYNC, heartbeat, EMCY,
// SDO expedited transfers and the three fixed PDOs of tasc's CiA 402 layout. Pure
// functions of frames: no state, no allocation, no socket; every decoder validates the
// identifier range and the length and returns std::nullopt on anything else.
#pragma once

#include <tasc/hal/canopen/can_frame.hpp>

#include <cstdint>
#include <optional>

namespace tasc::hal::canopen {

// ----- function codes (CiA 301 predefined connection set) -----------------------------
inline constexpr std::uint32_t kNmtId = 0x000;
inline constexpr std::uint32_t kSyncId = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180, kRpdo1Base = 0x200, kTpdo2Base = 0x280;
inline constexpr std::uint32_t kSdoTxBase = 0x580;  // server -> client (responses)
inline constexpr std::uint32_t kSdoRxBase = 0x600;  // client -> server (requests)
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

inline constexpr bool valid_node_id(int node) {
  return node >= 1 && node <= 127;
}

// ----- NMT ------------------------------------------------------------------------------
enum class NmtCommand : std::uint8_t {
  start = 0x01,
  stop = 0x02,
  enter_pre_operational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};
struct NmtMessage {
  NmtCommand command;
  std::uint8_t node;  // 0 = all nodes
};
CanFrame encode_nmt(NmtCommand c, std::uint8_t node);
std::optional<NmtMessage> decode_nmt(const CanFrame& f);

// ----- SYNC (no counter) -------------------------------------------------------------
CanFrame encode_sync(std::uint32_t cob_id = kSyncId);
bool is_sync(const CanFrame& f, std::uint32_t cob_id = kSyncId);

// ----- heartbeat ---------------------------------------------------------------------
enum class NmtState : std::uint8_t {
  boot_up = 0x00,
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F
};
struct Heartbeat {
  std::uint8_t node;
  NmtState state;
};
CanFrame encode_heartbeat(std::uint8_t node, NmtState s);
std::optional<Heartbeat> decode_heartbeat(const CanFrame& f);

// ----- EMCY --------------------------------------------------------------------------
struct Emergency {
  std::uint8_t node;
  std::uint16_t error_code;  // 0x0000 = error reset / no error
  std::uint8_t error_register;
  std::array<std::uint8_t, 5> manufacturer{};
};
CanFrame encode_emcy(const Emergency& e);
std::optional<Emergency> decode_emcy(const CanFrame& f);

// ----- SDO expedited ---------------------------------------------------------------
enum class SdoKind : std::uint8_t {
  download_request,   // client writes: index, subindex, 1..4 bytes
  download_response,  // server confirms a write
  upload_request,     // client reads
  upload_response,    // server answers a read with 1..4 bytes
  abort,              // either side; value = abort code
};
struct SdoMessage {
  SdoKind kind;
  std::uint8_t node;
  std::uint16_t index;
  std::uint8_t subindex;
  std::uint32_t value = 0;  // data (little endian, zero-extended) or abort code
  std::uint8_t size = 0;    // data bytes 1..4 (download request / upload response)
};
inline constexpr std::uint32_t kSdoAbortTimeout = 0x05040000;
inline constexpr std::uint32_t kSdoAbortUnsupported = 0x05040001;
inline constexpr std::uint32_t kSdoAbortNoObject = 0x06020000;
inline constexpr std::uint32_t kSdoAbortReadOnly = 0x06010002;
inline constexpr std::uint32_t kSdoAbortLength = 0x06070010;
inline constexpr std::uint32_t kSdoAbortValueRange = 0x06090030;
/// Requests go to 0x600 + node, responses and server aborts to 0x580 + node.
CanFrame encode_sdo(const SdoMessage& m, bool from_server);
/// from_server: decode a frame on 0x580 + node (response) or 0x600 + node (request).
std::optional<SdoMessage> decode_sdo(const CanFrame& f, bool from_server);

// ----- PDOs of the tasc CiA 402 layout (classic CAN, all synchronous) -------------
struct Rpdo1 {  // 0x6040 controlword (16) + 0x60FF target velocity (32) = 48 bits
  std::uint16_t controlword;
  std::int32_t target_velocity;  // drive units (encoder counts per second)
};
struct Tpdo1 {  // 0x6041 statusword (16) + 0x6064 position actual (32) = 48 bits
  std::uint16_t statusword;
  std::int32_t position;  // encoder counts
};
struct Tpdo2 {            // 0x606C velocity actual (32) + 0x6061 modes of operation display (8) = 40 bits
  std::int32_t velocity;  // counts per second
  std::int8_t mode_display;
};
CanFrame encode_rpdo1(std::uint32_t cob_id, const Rpdo1& p);
std::optional<Rpdo1> decode_rpdo1(const CanFrame& f);
CanFrame encode_tpdo1(std::uint32_t cob_id, const Tpdo1& p);
std::optional<Tpdo1> decode_tpdo1(const CanFrame& f);
CanFrame encode_tpdo2(std::uint32_t cob_id, const Tpdo2& p);
std::optional<Tpdo2> decode_tpdo2(const CanFrame& f);

// ----- controller errors (error frames) ------------------------------------------------
struct BusErrorFlags {
  bool bus_off = false;
  bool error_passive = false;
  bool warning = false;
  bool restarted = false;
  bool back_to_error_active = false;
};
/// std::nullopt for a frame that is not an error frame.
std::optional<BusErrorFlags> decode_error_frame(const CanFrame& f);
CanFrame encode_bus_off_error_frame();

// ----- little-endian helpers ----------------------------------------------------------
inline std::uint32_t get_le(const CanFrame& f, int at, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | f.data[static_cast<std::size_t>(at + i)];
  return v;
}
inline void put_le(CanFrame& f, int at, int bytes, std::uint32_t v) {
  for (int i = 0; i < bytes; ++i)
    f.data[static_cast<std::size_t>(at + i)] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace tasc::hal::canopen
