// The state of a SocketCAN interface as the kernel reports it (rtnetlink RTM_GETLINK):
// for the readiness check (`tasc doctor`) and diagnostics. Not real-time.
#pragma once

#include <cstdint>
#include <string>

namespace tasc::hal {

struct CanInterfaceStatus {
  bool kernel_can = false;   // socket(AF_CAN, SOCK_RAW, CAN_RAW) works: the kernel has CAN
  std::string kernel_error;  // why not (strerror of socket())
  bool exists = false;
  bool up = false;       // IFF_UP
  bool running = false;  // IFF_RUNNING (carrier; a controller in bus-off is not)
  std::string kind;      // "can" (a controller), "vcan", "vxcan", ... ("" if unknown)
  std::uint32_t txqueuelen = 0;
  // A real controller ("can"): its bit timing, state and error counters.
  bool has_can_info = false;
  std::uint32_t bitrate = 0;     // bit/s, 0 if not configured
  std::uint32_t restart_ms = 0;  // automatic restart after bus-off, 0: manual
  std::string state;  // "error-active", "error-warning", "error-passive", "bus-off", "stopped", ...
  std::uint16_t tx_errors = 0, rx_errors = 0;
  std::string error;  // a netlink failure, if any
};

/// Queries `name` (never throws; failures are in the fields).
CanInterfaceStatus query_can_interface(const std::string& name);

}  // namespace tasc::hal
