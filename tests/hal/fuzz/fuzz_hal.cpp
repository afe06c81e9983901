// libFuzzer target over the CANopen frame decoders (and everything a received frame
// reaches: the master's dispatch, a sensor node's decoding and supervision, a simulated
// drive's SDO server and PDO unpacking, a simulated sensor node's NMT) and
// over the hardware configuration parser. The first byte chooses: even = frames, odd =
// configuration text.
#include <tasc/hal/canopen/cia402.hpp>
#include <tasc/hal/canopen/eds.hpp>
#include <tasc/hal/canopen/master.hpp>
#include <tasc/hal/canopen/protocol.hpp>
#include <tasc/hal/canopen/simulated_drive.hpp>
#include <tasc/hal/hal_config.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

using namespace tasc::hal;
using namespace tasc::hal::canopen;

namespace {
const HalConfig& config() {
  static const HalConfig c = parse_hal_config(
      "backend: socketcan\ndrives:\n  - {node_id: 1, coordinate: q1}\n  - {node_id: 2, wheel: left}\n"
      "  - {node_id: 3, wheel: right}\nsensors:\n  - {name: ft, kind: canopen, node_id: 9, "
      "heartbeat_consumer_ms: 50,"
      " values: [{name: a, cob_id: 0x199, byte: 0, type: INTEGER16, scale: 0.1, min: -10, max: 10},"
      " {name: b, cob_id: 0x199, byte: 2, type: REAL32, freeze_ms: 5}, {name: c, cob_id: 0x299, byte: 0,"
      " type: UNSIGNED32}]}\n",
      "fuzz");
  return c;
}

void frames(const std::uint8_t* data, std::size_t size) {
  InMemoryCanNetwork net(2, 256);
  CanopenMaster master(config(), net.endpoint(0));
  SimulatedDriveSet drives(config(), net.endpoint(1));
  drives.power_on(0);
  master.configure(0);
  std::int64_t now = 0;
  const double v[3] = {0.1, -0.1, 0.2};
  // 12 bytes per frame: id (2), flags, len, data (8).
  for (std::size_t at = 0; at + 12 <= size; at += 12) {
    CanFrame f;
    f.id = (data[at] | (data[at + 1] << 8)) & 0x7FF;
    f.error = (data[at + 2] & 1) != 0;
    f.rtr = (data[at + 2] & 2) != 0;
    if (f.error) f.id = data[at] | (data[at + 1] << 8);
    f.len = data[at + 3] % 9;
    for (int i = 0; i < 8; ++i)
      f.data[static_cast<std::size_t>(i)] = data[at + 4 + static_cast<std::size_t>(i)];
    (void)decode_nmt(f), (void)decode_heartbeat(f), (void)decode_emcy(f), (void)decode_sdo(f, true),
        (void)decode_sdo(f, false), (void)decode_rpdo1(f), (void)decode_tpdo1(f), (void)decode_tpdo2(f),
        (void)decode_error_frame(f), (void)is_sync(f);
    if (const auto p = decode_tpdo1(f)) (void)state_from_statusword(p->statusword);
    if (const auto p = decode_rpdo1(f)) (void)command_from_controlword(p->controlword, 0);
    net.inject(0, f);
    net.inject(1, f);
    now += 500'000;
    drives.process(now);
    master.read(now);
    if ((data[at + 2] & 4) != 0) master.start(now);
    if ((data[at + 2] & 8) != 0) master.reset(now);
    master.write(now, v);
    std::array<MeasurementReading, kMaxSourceValues> r{};
    for (int k = 0; k < master.sensor_count(); ++k)
      master.sensor(k).sample(now, std::span<MeasurementReading>(
                                       r.data(), static_cast<std::size_t>(master.sensor(k).value_count())));
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if ((data[0] & 1) == 0) {
    frames(data + 1, size - 1);
  } else {
    const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
    try {
      if ((data[0] & 2) != 0)  // an EDS / DCF (CiA 306) for node 5
        (void)tasc::hal::canopen::parse_device_description(text, "fuzz.eds", 5);
      else
        (void)parse_hal_config(text, "fuzz.yaml");
    } catch (const ConfigError&) {
    }
  }
  return 0;
}
