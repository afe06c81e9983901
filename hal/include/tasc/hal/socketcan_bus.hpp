// The SocketCAN transport: one CAN_RAW socket, non-blocking, with receive filters and
// controller error frames (bus-off, error passive, restarts) enabled. Thin on purpose:
// all protocol logic is in canopen/, tested without a socket.
#pragma once

#include <tasc/hal/canopen/can_bus.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace tasc::hal {

class SocketCanBus : public canopen::CanBus {
 public:
  struct Filter {
    std::uint32_t id, mask;
  };
  /// Opens and binds; throws std::system_error naming the interface on failure (e.g. a
  /// kernel without CAN support, or no such interface). No filters = receive everything.
  explicit SocketCanBus(const std::string& interface, const std::vector<Filter>& filters = {});
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  bool send(const canopen::CanFrame& f) override;
  bool receive(canopen::CanFrame& f) override;
  int fd() const { return fd_; }
  /// Waits up to timeout_ns for a frame to arrive (not for the real-time path).
  bool wait_readable(std::int64_t timeout_ns) const;

 private:
  int fd_ = -1;
};

}  // namespace tasc::hal
