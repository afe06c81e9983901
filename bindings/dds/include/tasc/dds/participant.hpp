// The DDS domain and participant of a tasc process, the network configuration, the topic
// names and the QoS of each topic (docs/dds.md).
#pragma once

#include <memory>
#include <string>

#include "entity.hpp"

namespace tasc::dds {

struct NetworkSettings {
  int domain_id = 0;
  /// Cyclone configuration passed to dds_create_domain: XML fragments and/or file://
  /// URIs. Empty: the built-in default (loopback only, no multicast), or, with
  /// `interface` set, that interface with multicast allowed.
  std::string config;
  std::string interface;
  /// Topic namespace: rt/<ns>/state etc. (a ROS 2 namespace, e.g. "tasc" or "robot1/tasc").
  std::string ns = "tasc";
};

/// The configuration string for `s` (see NetworkSettings::config).
std::string network_config(const NetworkSettings& s);

/// ROS 2 topic name of `topic` ("state" -> "rt/tasc/state").
std::string topic_name(const NetworkSettings& s, const std::string& topic);

enum class TopicQos {
  state,        // best effort, volatile, keep last 1: the newest cycle is what counts
  state_all,    // the same, keep last 256: a reader that wants every cycle (monitor, tests)
  diagnostics,  // reliable, transient local, keep last 1: a late subscriber gets the picture
  command,      // reliable, volatile, keep last 16: no command is lost while matched
};
/// Fills `q` with the QoS of a topic kind (readers and writers use the same).
void set_qos(Qos& q, TopicQos kind);

class Participant {
 public:
  explicit Participant(const NetworkSettings& s);
  dds_entity_t get() const noexcept { return pp_.get(); }
  const NetworkSettings& settings() const noexcept { return s_; }

 private:
  NetworkSettings s_;
  std::shared_ptr<Entity> domain_;  // shared by the participants of one domain id in a process
  Entity pp_;
};

}  // namespace tasc::dds
