#include <tasc/hal/canopen/can_bus.hpp>

namespace tasc::hal::canopen {

InMemoryCanNetwork::InMemoryCanNetwork(int endpoints, std::size_t capacity) {
  endpoints_.reserve(static_cast<std::size_t>(endpoints));
  for (int i = 0; i < endpoints; ++i) endpoints_.emplace_back(this, capacity);
}

bool InMemoryCanNetwork::Endpoint::send(const CanFrame& f) {
  if (net_->disconnected_) return true;  // on the wire, but nobody hears it
  bool ok = true;
  for (auto& e : net_->endpoints_)
    if (&e != this) ok = e.push(f) && ok;
  return ok;
}

bool InMemoryCanNetwork::Endpoint::push(const CanFrame& f) {
  if (size_ == queue_.size()) return false;
  queue_[(head_ + size_) % queue_.size()] = f;
  ++size_;
  return true;
}

bool InMemoryCanNetwork::Endpoint::receive(CanFrame& f) {
  if (size_ == 0) return false;
  f = queue_[head_];
  head_ = (head_ + 1) % queue_.size();
  --size_;
  return true;
}

}  // namespace tasc::hal::canopen
