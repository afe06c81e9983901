#include <tasc/hal/socketcan_bus.hpp>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace tasc::hal {

namespace {
[[noreturn]] void fail(int fd, const std::string& what) {
  const int e = errno;
  if (fd >= 0) ::close(fd);
  throw std::system_error(e, std::generic_category(), what);
}
}  // namespace

SocketCanBus::SocketCanBus(const std::string& interface, const std::vector<Filter>& filters) {
  if (interface.empty() || interface.size() >= IFNAMSIZ)
    throw std::invalid_argument("socketcan: bad interface name '" + interface + "'");
  int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) fail(fd, "socketcan: socket(PF_CAN, SOCK_RAW, CAN_RAW) (does this kernel have CAN support?)");
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) fail(fd, "socketcan: no CAN interface '" + interface + "'");
  const can_err_mask_t err = CAN_ERR_BUSOFF | CAN_ERR_CRTL | CAN_ERR_RESTARTED | CAN_ERR_TX_TIMEOUT;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err, sizeof err) < 0)
    fail(fd, "socketcan: CAN_RAW_ERR_FILTER on '" + interface + "'");
  if (!filters.empty()) {
    std::vector<can_filter> f;
    for (const auto& x : filters) f.push_back({x.id, x.mask});
    if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, f.data(),
                     static_cast<socklen_t>(f.size() * sizeof(can_filter))) < 0)
      fail(fd, "socketcan: CAN_RAW_FILTER on '" + interface + "'");
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0)
    fail(fd, "socketcan: bind to '" + interface + "'");
  fd_ = fd;
}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

bool SocketCanBus::send(const canopen::CanFrame& f) {
  can_frame c{};
  c.can_id = f.error ? (CAN_ERR_FLAG | (f.id & CAN_ERR_MASK)) : (f.id & CAN_SFF_MASK);
  if (f.rtr) c.can_id |= CAN_RTR_FLAG;
  c.len = f.len > 8 ? 8 : f.len;
  std::memcpy(c.data, f.data.data(), 8);
  return ::write(fd_, &c, sizeof c) == static_cast<ssize_t>(sizeof c);  // EAGAIN/ENOBUFS: false
}

bool SocketCanBus::receive(canopen::CanFrame& f) {
  can_frame c{};
  for (;;) {
    const ssize_t n = ::read(fd_, &c, sizeof c);
    if (n != static_cast<ssize_t>(sizeof c)) return false;  // EAGAIN: nothing waiting
    if ((c.can_id & CAN_EFF_FLAG) != 0 && (c.can_id & CAN_ERR_FLAG) == 0) continue;  // 29-bit: not CANopen
    f.error = (c.can_id & CAN_ERR_FLAG) != 0;
    f.rtr = (c.can_id & CAN_RTR_FLAG) != 0;
    f.id = f.error ? (c.can_id & CAN_ERR_MASK) : (c.can_id & CAN_SFF_MASK);
    f.len = c.len > 8 ? 8 : c.len;
    std::memcpy(f.data.data(), c.data, 8);
    return true;
  }
}

bool SocketCanBus::wait_readable(std::int64_t timeout_ns) const {
  pollfd p{fd_, POLLIN, 0};
  return ::poll(&p, 1, static_cast<int>(timeout_ns / 1'000'000)) > 0;
}

}  // namespace tasc::hal
