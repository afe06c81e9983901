// A classic CAN frame as the protocol code sees it: identifier, length, eight data bytes
// and the two flags that matter here. The transport maps it to and from struct can_frame;
// the protocol code never includes a socket header.
#pragma once

#include <array>
#include <cstdint>

namespace tasc::hal::canopen {

struct CanFrame {
  std::uint32_t id = 0;  // 11-bit identifier, or the error class bits when error is set
  std::uint8_t len = 0;  // 0..8
  std::array<std::uint8_t, 8> data{};
  bool rtr = false;
  bool error = false;  // an error frame from the controller (CAN_ERR_FLAG)
};

// Error-frame classes and controller bits, the values of <linux/can/error.h>.
inline constexpr std::uint32_t kErrCrtl = 0x004;    // controller problems, details in data[1]
inline constexpr std::uint32_t kErrBusOff = 0x040;  // bus off
inline constexpr std::uint32_t kErrRestarted = 0x100;
inline constexpr std::uint8_t kErrCrtlRxWarning = 0x04, kErrCrtlTxWarning = 0x08;
inline constexpr std::uint8_t kErrCrtlRxPassive = 0x10, kErrCrtlTxPassive = 0x20;
inline constexpr std::uint8_t kErrCrtlActive = 0x40;

}  // namespace tasc::hal::canopen
