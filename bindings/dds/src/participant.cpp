#include <tasc/dds/participant.hpp>

#include <map>
#include <mutex>
#include <stdexcept>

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
         "<Discovery><ParticipantIndex>default</ParticipantIndex></Discovery></Domain></CycloneDDS>";
}

std::string topic_name(const NetworkSettings& s, const std::string& topic) {
  if (s.ns.empty() || s.ns.front() == '/' || s.ns.back() == '/')
    throw std::invalid_argument("dds: the namespace '" + s.ns +
                                "' must be non-empty without a leading or "
                                "trailing '/'");
  return "rt/" + s.ns + "/" + topic;
}

void set_qos(Qos& q, TopicQos kind) {
  switch (kind) {
    case TopicQos::state:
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
      dds_qset_reliability(q.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(q.get(), DDS_DURABILITY_VOLATILE);
      dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, 16);
      break;
  }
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
