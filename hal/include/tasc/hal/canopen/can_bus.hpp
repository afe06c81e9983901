// The transport seen by the protocol code: non-blocking send and receive of single
// frames. SocketCanBus implements it on a CAN_RAW socket; InMemoryCanNetwork connects
// endpoints in-process for tests (no socket), with fixed-size queues.
#pragma once

#include <tasc/hal/canopen/can_frame.hpp>

#include <array>
#include <cstddef>
#include <vector>

namespace tasc::hal::canopen {

class CanBus {
 public:
  virtual ~CanBus() = default;
  /// false when the frame could not be queued (transmit buffer full, interface down).
  virtual bool send(const CanFrame& f) = 0;
  /// false when no frame is waiting. Never blocks.
  virtual bool receive(CanFrame& f) = 0;
};

/// A broadcast bus in memory: a frame sent by one endpoint reaches every other endpoint.
/// Capacity is fixed at construction; send() fails when a receiver's queue is full.
class InMemoryCanNetwork {
 public:
  explicit InMemoryCanNetwork(int endpoints, std::size_t capacity = 4096);
  CanBus& endpoint(int i) { return endpoints_[static_cast<std::size_t>(i)]; }
  /// Delivers a frame (e.g. a controller error frame) to one endpoint only.
  bool inject(int endpoint, const CanFrame& f) {
    return endpoints_[static_cast<std::size_t>(endpoint)].push(f);
  }
  /// Drop every frame sent from now on (a cut cable), or not.
  void set_disconnected(bool d) { disconnected_ = d; }

 private:
  class Endpoint : public CanBus {
   public:
    Endpoint(InMemoryCanNetwork* net, std::size_t capacity) : net_(net), queue_(capacity) {}
    bool send(const CanFrame& f) override;
    bool receive(CanFrame& f) override;
    bool push(const CanFrame& f);

   private:
    InMemoryCanNetwork* net_;
    std::vector<CanFrame> queue_;  // ring, allocated once
    std::size_t head_ = 0, size_ = 0;
  };
  std::vector<Endpoint> endpoints_;
  bool disconnected_ = false;
};

}  // namespace tasc::hal::canopen
