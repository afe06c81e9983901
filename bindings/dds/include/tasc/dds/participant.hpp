// The DDS domain and participant of a tasc process, the network configuration, the topic
// names and the QoS of each topic (docs/dds.md).
#pragma once

#include <cstdint>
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

/// The IPv4 address (network order) the domain's sockets are bound to for `s`: 127.0.0.1 with
/// the built-in configuration, the interface's address with `interface` (unicast sockets;
/// multicast ones stay on the wildcard), 0 (Cyclone's choice, the wildcard) with `config`.
std::uint32_t bind_address(const NetworkSettings& s);

/// ROS 2 topic name of `topic` ("state" -> "rt/tasc/state").
std::string topic_name(const NetworkSettings& s, const std::string& topic);

enum class TopicQos {
  state,        // reliable, volatile, keep last kStateHistory (writers; state and joint_states): what
                // a default ROS 2 subscription (reliable, volatile, keep last 10) and a sensor-data one
                // (best effort) both match; keep last bounds what a stuck reader holds in the writer
  measurement,  // a sensor stream (rt/<ns>/measurements/<sensor>): best effort, volatile, keep last 1:
                // the newest frame is what counts; a lost one is superseded, a late one is worth nothing
  state_all,    // the same, keep last 256: a reader that wants every cycle (monitor, tests)
  diagnostics,  // reliable, transient local, keep last 1: a late subscriber gets the picture
  command,      // reliable, volatile; writers keep the last kCommandHistory, readers keep all up to
                // kCommandHistory unread (then refuse, the writer retransmits): nothing lost while matched
};
/// Commands (and replies) a writer keeps for retransmission, and a reader holds unread at most.
inline constexpr int kCommandHistory = 1024;
/// States (and joint states) a writer keeps for retransmission to a reliable reader: the depth of a
/// default ROS 2 subscription. Older unacknowledged ones are dropped, so a reader that stops
/// acknowledging never makes the writer hold (or wait for) more than these.
inline constexpr int kStateHistory = 10;
/// The longest a state write waits when Cyclone throttles the writer (unacknowledged data above
/// its high-water mark); then the sample is not sent and counted (BridgeStats::states_timed_out).
inline constexpr dds_duration_t kStateMaxBlocking = DDS_MSECS(10);
enum class Role { writer, reader };
/// Fills `q` with the QoS of a topic kind (readers and writers the same, but for the history
/// of `command`).
void set_qos(Qos& q, TopicQos kind, Role role = Role::writer);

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
