#include <tasc/dds/participant.hpp>

#include <arpa/inet.h>
#include <dlfcn.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>

namespace tasc::dds::detail {
// Cyclone DDS (0.10) binds its receive sockets to INADDR_ANY whatever interface it is
// configured for: a loopback-only configuration would still take datagrams from every
// network. While dds_create_domain runs on this thread (that is where Cyclone creates and
// binds every socket of the domain) this holds the IPv4 address those sockets must be
// bound to instead (network order; 0: leave the address as Cyclone gives it).
thread_local std::uint32_t t_bind_address = 0;
}  // namespace tasc::dds::detail

// The process's bind(): Cyclone's calls resolve to this definition (an executable's symbol
// comes first), which only rewrites an INADDR_ANY bind made by dds_create_domain when the
// configuration names one interface: every socket with the loopback configuration, the
// unicast ones (no SO_REUSEADDR) with --dds-interface, since multicast reception on Linux
// needs the wildcard address. Any other bind passes through unchanged.
extern "C" int bind(int fd, const struct sockaddr* addr, socklen_t len) noexcept {
  using Bind = int (*)(int, const struct sockaddr*, socklen_t);
  static const Bind real = reinterpret_cast<Bind>(dlsym(RTLD_NEXT, "bind"));
  if (!real) {
    errno = ENOSYS;
    return -1;
  }
  const std::uint32_t to = tasc::dds::detail::t_bind_address;
  if (to != 0 && addr && addr->sa_family == AF_INET && len >= static_cast<socklen_t>(sizeof(sockaddr_in))) {
    sockaddr_in a;
    std::memcpy(&a, addr, sizeof a);
    int reuse = 0;
    socklen_t n = sizeof reuse;
    const bool multicast = to != htonl(INADDR_LOOPBACK) &&
                           getsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &reuse, &n) == 0 && reuse != 0;
    if (a.sin_addr.s_addr == htonl(INADDR_ANY) && !multicast) {
      a.sin_addr.s_addr = to;
      return real(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
    }
  }
  return real(fd, addr, len);
}

namespace tasc::dds {

std::string network_config(const NetworkSettings& s) {
  if (!s.config.empty()) return s.config;
  // Unicast discovery needs participant indices; a few tens of processes per host.
  const std::string discovery =
      "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
      "<MaxAutoParticipantIndex>50</MaxAutoParticipantIndex>";
  if (s.interface.empty())
    return "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
           "</Interfaces><AllowMulticast>false</AllowMulticast></General>" +
           discovery + "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>";
  for (char c : s.interface)
    if (c == '<' || c == '>' || c == '"' || c == '&')
      throw std::invalid_argument("dds: the interface name '" + s.interface + "' is not a name");
  return "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"" + s.interface +
         "\"/></Interfaces><AllowMulticast>default</AllowMulticast></General>" +
         "<Discovery><ParticipantIndex>none</ParticipantIndex></Discovery></Domain></CycloneDDS>";
}

std::string topic_name(const NetworkSettings& s, const std::string& topic) {
  if (s.ns.empty() || s.ns.front() == '/' || s.ns.back() == '/')
    throw std::invalid_argument("dds: the namespace '" + s.ns +
                                "' must be non-empty without a leading or "
                                "trailing '/'");
  return "rt/" + s.ns + "/" + topic;
}

void set_qos(Qos& q, TopicQos kind, Role role) {
  switch (kind) {
    case TopicQos::state:
      // Reliable: a default ROS 2 subscription is reliable and matches no best-effort writer; a
      // best-effort reader (sensor-data QoS, tasc monitor) matches a reliable writer too. Keep
      // last: a reader that stops acknowledging costs the writer kStateHistory samples, no more.
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, kStateMaxBlocking);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, kStateHistory);
      break;
    case TopicQos::measurement:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
      break;
    case TopicQos::state_all:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 256);
      break;
    case TopicQos::diagnostics:
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(q.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 1);
      break;
    case TopicQos::command:
      // Nothing may be lost: a writer keeps the last kCommandHistory for retransmission (keep
      // last: a stuck reader never blocks it), a reader keeps all, up to kCommandHistory unread,
      // beyond which it refuses (the writer retransmits later) instead of overwriting.
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      if (role == Role::reader) {
        dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
        dds_qset_resource_limits(q.get(), kCommandHistory, DDS_LENGTH_UNLIMITED, kCommandHistory);
      } else {
        dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, kCommandHistory);
      }
      break;
  }
}

std::uint32_t bind_address(const NetworkSettings& s) {
  if (!s.config.empty()) return 0;  // a configuration of the user's: used as is
  if (s.interface.empty()) return htonl(INADDR_LOOPBACK);
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return 0;
  std::uint32_t a = 0;
  for (const ifaddrs* i = list; i && a == 0; i = i->ifa_next)
    if (i->ifa_addr && i->ifa_addr->sa_family == AF_INET && s.interface == i->ifa_name)
      a = reinterpret_cast<const sockaddr_in*>(i->ifa_addr)->sin_addr.s_addr;
  freeifaddrs(list);
  return a;  // 0 if the interface has no IPv4 address: Cyclone reports the interface itself
}

namespace {
std::shared_ptr<Entity> domain_for(const NetworkSettings& s) {
  static std::mutex m;
  static std::map<int, std::weak_ptr<Entity>> domains;
  if (s.domain_id < 0 || s.domain_id > 232)
    throw std::invalid_argument("dds: domain id " + std::to_string(s.domain_id) + " is not in 0..232");
  std::lock_guard lock(m);
  if (auto d = domains[s.domain_id].lock()) return d;
  const std::string config = network_config(s);
  struct Scope {  // the bind address only for this thread's dds_create_domain
    explicit Scope(std::uint32_t a) { detail::t_bind_address = a; }
    ~Scope() { detail::t_bind_address = 0; }
  } scope(bind_address(s));
  auto d =
      std::make_shared<Entity>(dds_create_domain(static_cast<dds_domainid_t>(s.domain_id), config.c_str()),
                               "dds_create_domain(" + std::to_string(s.domain_id) + ")");
  domains[s.domain_id] = d;
  return d;
}
}  // namespace

Participant::Participant(const NetworkSettings& s)
    : s_(s),
      domain_(domain_for(s)),
      pp_(dds_create_participant(static_cast<dds_domainid_t>(s.domain_id), nullptr, nullptr),
          "dds_create_participant(" + std::to_string(s.domain_id) + ")") {}

}  // namespace tasc::dds
