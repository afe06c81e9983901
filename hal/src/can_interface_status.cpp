#include <tasc/hal/can_interface_status.hpp>

#include <linux/can.h>
#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace tasc::hal {
namespace {

const char* state_name(std::uint32_t s) {
  switch (s) {
    case CAN_STATE_ERROR_ACTIVE: return "error-active";
    case CAN_STATE_ERROR_WARNING: return "error-warning";
    case CAN_STATE_ERROR_PASSIVE: return "error-passive";
    case CAN_STATE_BUS_OFF: return "bus-off";
    case CAN_STATE_STOPPED: return "stopped";
    case CAN_STATE_SLEEPING: return "sleeping";
    default: return "unknown";
  }
}

/// Walks the attributes in [data, data + len) and calls f(type, payload, payload_len).
template <class F>
void for_each_attr(const void* data, std::size_t len, F&& f) {
  const auto* p = static_cast<const unsigned char*>(data);
  while (len >= sizeof(rtattr)) {
    const auto* a = reinterpret_cast<const rtattr*>(p);
    if (a->rta_len < sizeof(rtattr) || a->rta_len > len) return;
    f(a->rta_type & NLA_TYPE_MASK, RTA_DATA(a), static_cast<std::size_t>(RTA_PAYLOAD(a)));
    const std::size_t step = RTA_ALIGN(a->rta_len);
    if (step >= len) return;
    p += step;
    len -= step;
  }
}

template <class T>
bool get(const void* payload, std::size_t n, T& out) {
  if (n < sizeof(T)) return false;
  std::memcpy(&out, payload, sizeof(T));
  return true;
}

}  // namespace

CanInterfaceStatus query_can_interface(const std::string& name) {
  CanInterfaceStatus s;
  if (const int fd = ::socket(AF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW); fd >= 0) {
    s.kernel_can = true;
    ::close(fd);
  } else {
    s.kernel_error = std::strerror(errno);
  }
  if (name.empty() || name.size() >= IFNAMSIZ) {
    s.error = "not an interface name";
    return s;
  }
  const unsigned index = ::if_nametoindex(name.c_str());
  if (index == 0) return s;
  s.exists = true;

  const int nl = ::socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (nl < 0) {
    s.error = std::string("netlink socket: ") + std::strerror(errno);
    return s;
  }
  timeval tv{1, 0};  // never wait long for the kernel
  ::setsockopt(nl, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  struct {
    nlmsghdr h;
    ifinfomsg i;
  } req{};
  req.h.nlmsg_len = NLMSG_LENGTH(sizeof(ifinfomsg));
  req.h.nlmsg_type = RTM_GETLINK;
  req.h.nlmsg_flags = NLM_F_REQUEST;
  req.h.nlmsg_seq = 1;
  req.i.ifi_family = AF_UNSPEC;
  req.i.ifi_index = static_cast<int>(index);
  alignas(nlmsghdr) static thread_local unsigned char buf[32768];
  if (::send(nl, &req, req.h.nlmsg_len, 0) < 0) {
    s.error = std::string("netlink send: ") + std::strerror(errno);
    ::close(nl);
    return s;
  }
  const ssize_t n = ::recv(nl, buf, sizeof buf, MSG_TRUNC);
  ::close(nl);
  if (n < 0) {
    s.error = std::string("netlink recv: ") + std::strerror(errno);
    return s;
  }
  if (static_cast<std::size_t>(n) > sizeof buf) {
    s.error = "netlink: the reply is longer than " + std::to_string(sizeof buf) + " bytes";
    return s;
  }
  auto len = static_cast<unsigned>(n);
  for (auto* h = reinterpret_cast<nlmsghdr*>(buf); NLMSG_OK(h, len); h = NLMSG_NEXT(h, len)) {
    if (h->nlmsg_type == NLMSG_ERROR) {
      if (h->nlmsg_len < NLMSG_LENGTH(sizeof(nlmsgerr))) {
        s.error = "netlink: a short error message";
        return s;
      }
      const auto* e = static_cast<const nlmsgerr*>(NLMSG_DATA(h));
      s.error = std::string("netlink: ") + std::strerror(-e->error);
      return s;
    }
    if (h->nlmsg_type != RTM_NEWLINK || h->nlmsg_len < NLMSG_LENGTH(sizeof(ifinfomsg))) continue;
    const auto* info = static_cast<const ifinfomsg*>(NLMSG_DATA(h));
    s.up = info->ifi_flags & IFF_UP;
    s.running = info->ifi_flags & IFF_RUNNING;
    for_each_attr(IFLA_RTA(info), IFLA_PAYLOAD(h), [&](int type, const void* p, std::size_t l) {
      if (type == IFLA_TXQLEN) get(p, l, s.txqueuelen);
      if (type != IFLA_LINKINFO) return;
      for_each_attr(p, l, [&](int t2, const void* p2, std::size_t l2) {
        if (t2 == IFLA_INFO_KIND)
          s.kind.assign(static_cast<const char*>(p2), strnlen(static_cast<const char*>(p2), l2));
        if (t2 != IFLA_INFO_DATA) return;
        s.has_can_info = true;
        for_each_attr(p2, l2, [&](int t3, const void* p3, std::size_t l3) {
          if (t3 == IFLA_CAN_BITTIMING) {
            can_bittiming bt{};
            if (get(p3, l3, bt)) s.bitrate = bt.bitrate;
          } else if (t3 == IFLA_CAN_STATE) {
            std::uint32_t st = 0;
            if (get(p3, l3, st)) s.state = state_name(st);
          } else if (t3 == IFLA_CAN_RESTART_MS) {
            get(p3, l3, s.restart_ms);
          } else if (t3 == IFLA_CAN_BERR_COUNTER) {
            can_berr_counter c{};
            if (get(p3, l3, c)) s.tx_errors = c.txerr, s.rx_errors = c.rxerr;
          }
        });
      });
    });
  }
  return s;
}

}  // namespace tasc::hal
