// A lock-free single-producer / single-consumer ring of fixed capacity, the hand-over from
// the real-time cycle to non-real-time consumers (logging, CSV, DDS later).
//
// * Fixed size: the slots are allocated once, in the constructor, and never again.
// * The producer never blocks: when the ring is full, the item is dropped and counted
//   (dropped()); it never waits for the consumer.
// * Exactly one producer thread and one consumer thread may use it at a time. pushed(),
//   dropped() and size_approx() may be read from any thread.
//
// Indices are free-running 64-bit counters (never wrap in practice); slot = index & mask.
// The producer publishes a slot with a release store of the head, the consumer frees it
// with a release store of the tail; each side caches the other's index so that the common
// case touches only its own cache line.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace tasc::realtime {

template <class T>
class SpscRing {
  static_assert(std::is_default_constructible_v<T>, "ring items are preallocated");

 public:
  /// Capacity rounded up to a power of two (at least 2).
  explicit SpscRing(std::size_t capacity) : capacity_(round_up(capacity)), mask_(capacity_ - 1) {
    slots_ = std::make_unique<T[]>(capacity_);
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  std::size_t capacity() const noexcept { return capacity_; }

  // ----- producer ------------------------------------------------------------------------
  /// The next free slot, to be filled in place and published with commit(); nullptr if
  /// the ring is full (the item counts as dropped; do not call commit()).
  T* claim() noexcept {
    const std::uint64_t head = head_.value.load(std::memory_order_relaxed);
    if (head - cached_tail_ >= capacity_) {
      cached_tail_ = tail_.value.load(std::memory_order_acquire);
      if (head - cached_tail_ >= capacity_) {
        dropped_.value.store(dropped_.value.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
        return nullptr;
      }
    }
    return &slots_[head & mask_];
  }
  /// Publishes the slot returned by the last successful claim().
  void commit() noexcept {
    head_.value.store(head_.value.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

  /// Copies `item` in; false (and counted as dropped) if the ring is full.
  bool try_push(const T& item) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    T* slot = claim();
    if (slot == nullptr) return false;
    *slot = item;
    commit();
    return true;
  }

  // ----- consumer ------------------------------------------------------------------------
  /// The oldest published item, or nullptr if the ring is empty; release() frees it.
  const T* front() noexcept {
    const std::uint64_t tail = tail_.value.load(std::memory_order_relaxed);
    if (tail == cached_head_) {
      cached_head_ = head_.value.load(std::memory_order_acquire);
      if (tail == cached_head_) return nullptr;
    }
    return &slots_[tail & mask_];
  }
  void release() noexcept {
    tail_.value.store(tail_.value.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

  /// Moves the oldest item out; false if the ring is empty.
  bool try_pop(T& out) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    const T* item = front();
    if (item == nullptr) return false;
    out = *item;
    release();
    return true;
  }

  // ----- any thread ----------------------------------------------------------------------
  /// Items published so far.
  std::uint64_t pushed() const noexcept { return head_.value.load(std::memory_order_acquire); }
  /// Items the producer could not hand over because the ring was full.
  std::uint64_t dropped() const noexcept { return dropped_.value.load(std::memory_order_relaxed); }
  /// Items waiting for the consumer (a snapshot; exact only when both sides are idle).
  std::size_t size_approx() const noexcept {
    const std::uint64_t tail = tail_.value.load(std::memory_order_acquire);
    const std::uint64_t head = head_.value.load(std::memory_order_acquire);
    return head >= tail ? static_cast<std::size_t>(head - tail) : 0;
  }

 private:
  static std::size_t round_up(std::size_t n) {
    if (n > (std::size_t{1} << 40)) throw std::invalid_argument("SpscRing: capacity too large");
    std::size_t c = 2;
    while (c < n) c <<= 1;
    return c;
  }

  // Each index on its own cache line (no false sharing between the two threads).
  static constexpr std::size_t kLine = 64;
  struct alignas(kLine) Index {
    std::atomic<std::uint64_t> value{0};
  };
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free);

  const std::size_t capacity_, mask_;
  std::unique_ptr<T[]> slots_;
  Index head_;                                    // written by the producer
  alignas(kLine) std::uint64_t cached_tail_ = 0;  // producer's copy of tail_
  Index tail_;                                    // written by the consumer
  alignas(kLine) std::uint64_t cached_head_ = 0;  // consumer's copy of head_
  Index dropped_;                                 // written by the producer
};

}  // namespace tasc::realtime
