// The latest value of a stream, handed from one writer thread to one reader thread
// wait-free: a triple buffer of a fixed-size value.
//
// * Latest wins: every publish() replaces the value the reader has not picked up yet; the
//   reader gets the newest published value, never an older one after a newer one.
// * Wait-free on both sides: one atomic exchange (publish, and a read that finds a new
//   value) or one atomic load (a read that finds none); no lock, no retry loop, no
//   allocation (the three slots live inside the object), no syscall.
// * Never torn: the writer fills a slot no reader can see (its back slot) and hands it over
//   whole with the exchange; the reader's front slot is its own until its next read().
// * Exactly one writer thread and one reader thread at a time.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace tasc::dds {

template <class T>
class LatestValue {
  static_assert(std::is_trivially_copyable_v<T>, "a fixed-size plain value");

 public:
  LatestValue() = default;
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  // ----- writer --------------------------------------------------------------------------
  /// The slot to fill before publish() (the writer's own; it holds an old value).
  T& back() noexcept { return slots_[back_].value; }
  /// Hands the back slot to the reader as the newest value; the writer gets a free slot back.
  void publish() noexcept { back_ = middle_.exchange(back_ | kNew, std::memory_order_acq_rel) & kIndex; }

  // ----- reader --------------------------------------------------------------------------
  /// The newest published value (T{} before the first); valid until the next read().
  const T& read() noexcept {
    if (middle_.load(std::memory_order_relaxed) & kNew)
      front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return slots_[front_].value;
  }

 private:
  static constexpr std::uint8_t kIndex = 0x3, kNew = 0x4;
  struct alignas(64) Slot {
    T value{};
  };
  std::array<Slot, 3> slots_{};
  std::uint8_t back_ = 0;                            // writer's
  alignas(64) std::atomic<std::uint8_t> middle_{1};  // the slot in between, kNew: not read yet
  alignas(64) std::uint8_t front_ = 2;               // reader's
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free);
};

}  // namespace tasc::dds
