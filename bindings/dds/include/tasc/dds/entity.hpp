// Small RAII types over the Cyclone DDS C API: one handle, one dds_delete; every return
// code checked, a failure thrown as DdsError naming the call and Cyclone's reason.
#pragma once

#include <dds/dds.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace tasc::dds {

class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t rc)
      : std::runtime_error("dds: " + what + " failed: " + dds_strretcode(rc) + " (" + std::to_string(rc) +
                           ")"),
        rc_(rc) {}
  dds_return_t code() const noexcept { return rc_; }

 private:
  dds_return_t rc_;
};

/// rc if it is not an error (>= 0), else throws DdsError naming `what`.
inline dds_return_t check(dds_return_t rc, const std::string& what) {
  if (rc < 0) throw DdsError(what, rc);
  return rc;
}

/// An entity handle (participant, topic, reader, writer, waitset, condition, domain).
class Entity {
 public:
  Entity() = default;
  Entity(dds_entity_t handle, const std::string& what) : h_(check(handle, what)) {}
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& o) noexcept : h_(std::exchange(o.h_, 0)) {}
  Entity& operator=(Entity&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = std::exchange(o.h_, 0);
    }
    return *this;
  }
  ~Entity() { reset(); }
  /// Deletes the entity (and its children). A parent deleted first already took it with it.
  void reset() noexcept {
    if (h_ > 0) (void)dds_delete(h_);
    h_ = 0;
  }
  dds_entity_t get() const noexcept { return h_; }
  explicit operator bool() const noexcept { return h_ > 0; }

 private:
  dds_entity_t h_ = 0;
};

/// A QoS object (dds_create_qos / dds_delete_qos).
class Qos {
 public:
  Qos() : q_(dds_create_qos()) {
    if (!q_) throw std::runtime_error("dds: dds_create_qos failed (out of memory)");
  }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  ~Qos() { dds_delete_qos(q_); }
  dds_qos_t* get() const noexcept { return q_; }

 private:
  dds_qos_t* q_;
};

/// A listener (dds_create_listener / dds_delete_listener); its callbacks run on Cyclone's
/// receive thread.
class Listener {
 public:
  explicit Listener(void* arg) : l_(dds_create_listener(arg)) {
    if (!l_) throw std::runtime_error("dds: dds_create_listener failed (out of memory)");
  }
  Listener(const Listener&) = delete;
  Listener& operator=(const Listener&) = delete;
  ~Listener() { dds_delete_listener(l_); }
  dds_listener_t* get() const noexcept { return l_; }

 private:
  dds_listener_t* l_;
};

}  // namespace tasc::dds
