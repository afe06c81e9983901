// Timing statistics of a periodic loop without allocation: a fixed-bin histogram of
// durations in nanoseconds plus exact count, min, max and sum.
//
// Bins (fixed at compile time, kBins of them): 0..63 ns one bin per nanosecond, then
// 64 bins per octave ([64, 128) ns in 1 ns bins, [128, 256) in 2 ns bins, ...,
// [2^k, 2^(k+1)) in 2^(k-6) ns bins), up to 2^kMaxOctave ns (about 18 minutes); larger
// values land in the last bin. So every bin is at most 1/64 = 1.6 % of its lower edge
// wide, and a percentile read from the histogram is within 1.6 % of the exact one.
//
// One thread records (the real-time cycle): record() is a handful of relaxed atomic
// stores, no allocation, no lock, no read-modify-write. Any other thread may read the
// histogram and its summary at any time (the ring's consumers, `tasc run` at the end); a
// concurrent reader may see a record half applied (count and bins of neighbouring
// records), never a torn value.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace tasc::realtime {

/// What the histogram says about a distribution (all in ns). Percentiles are the largest
/// value of the bin holding that rank, clamped to [min, max]: never below the exact one.
struct TimingSummary {
  std::uint64_t count = 0;
  std::int64_t min = 0, max = 0;
  double mean = 0;
  std::int64_t median = 0, p99 = 0, p999 = 0;
};

class TimingHistogram {
 public:
  static constexpr int kSubBits = 6;  // 64 bins per octave
  static constexpr int kSub = 1 << kSubBits;
  static constexpr int kMaxOctave = 40;  // 2^40 ns = 1100 s
  static constexpr int kBins = kSub + (kMaxOctave - kSubBits) * kSub;

  TimingHistogram() { reset(); }
  TimingHistogram(const TimingHistogram&) = delete;
  TimingHistogram& operator=(const TimingHistogram&) = delete;

  /// Not while another thread records.
  void reset() noexcept {
    for (auto& b : bins_) b.store(0, std::memory_order_relaxed);
    count_.store(0, std::memory_order_relaxed);
    sum_.store(0, std::memory_order_relaxed);
    min_.store(std::numeric_limits<std::int64_t>::max(), std::memory_order_relaxed);
    max_.store(0, std::memory_order_relaxed);
  }

  /// Single writer. Negative values count as 0.
  void record(std::int64_t ns) noexcept {
    if (ns < 0) ns = 0;
    auto& b = bins_[static_cast<std::size_t>(bin_of(ns))];
    b.store(b.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    sum_.store(sum_.load(std::memory_order_relaxed) + ns, std::memory_order_relaxed);
    if (ns < min_.load(std::memory_order_relaxed)) min_.store(ns, std::memory_order_relaxed);
    if (ns > max_.load(std::memory_order_relaxed)) max_.store(ns, std::memory_order_relaxed);
    count_.store(count_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

  // ----- bins --------------------------------------------------------------------------------
  static constexpr int bin_of(std::int64_t ns) noexcept {
    if (ns < kSub) return static_cast<int>(ns < 0 ? 0 : ns);
    const auto v = static_cast<std::uint64_t>(ns);
    const int e = std::bit_width(v) - 1;  // 2^e <= v < 2^(e+1), e >= kSubBits
    if (e >= kMaxOctave) return kBins - 1;
    const int sub = static_cast<int>((v >> (e - kSubBits)) - kSub);
    return kSub + (e - kSubBits) * kSub + sub;
  }
  /// [lower, upper) of bin i in ns.
  static constexpr std::int64_t bin_lower(int i) noexcept {
    if (i < kSub) return i;
    const int e = (i - kSub) / kSub + kSubBits, sub = (i - kSub) % kSub;
    return static_cast<std::int64_t>(kSub + sub) << (e - kSubBits);
  }
  static constexpr std::int64_t bin_upper(int i) noexcept {
    if (i < kSub) return i + 1;
    if (i == kBins - 1) return std::numeric_limits<std::int64_t>::max();
    const int e = (i - kSub) / kSub + kSubBits;
    return bin_lower(i) + (std::int64_t{1} << (e - kSubBits));
  }
  std::uint64_t bin_count(int i) const noexcept {
    return bins_[static_cast<std::size_t>(i)].load(std::memory_order_relaxed);
  }

  // ----- readers (any thread) ------------------------------------------------------------------
  std::uint64_t count() const noexcept { return count_.load(std::memory_order_acquire); }

  /// The value at quantile q in [0, 1]: the largest value of the bin holding the
  /// ceil(q * count)-th smallest record, clamped to [min, max]; q = 0 and 1 give the exact
  /// min and max.
  std::int64_t percentile(double q) const noexcept { return percentile(q, count(), min(), max()); }

  std::int64_t min() const noexcept {
    const auto m = min_.load(std::memory_order_relaxed);
    return m == std::numeric_limits<std::int64_t>::max() ? 0 : m;
  }
  std::int64_t max() const noexcept { return max_.load(std::memory_order_relaxed); }

  TimingSummary summary() const noexcept {
    TimingSummary s;
    s.count = count();
    if (s.count == 0) return s;
    s.min = min();
    s.max = max();
    s.mean = static_cast<double>(sum_.load(std::memory_order_relaxed)) / static_cast<double>(s.count);
    s.median = percentile(0.5, s.count, s.min, s.max);
    s.p99 = percentile(0.99, s.count, s.min, s.max);
    s.p999 = percentile(0.999, s.count, s.min, s.max);
    return s;
  }

 private:
  std::int64_t percentile(double q, std::uint64_t n, std::int64_t lo, std::int64_t hi) const noexcept {
    if (n == 0) return 0;
    if (q <= 0) return lo;  // the exact extremes
    if (q >= 1) return hi;
    // ceil(q n), forgiving the rounding of q (0.999 * 10000 is 9990.000000000002 in double).
    auto rank = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(n) - 1e-6));
    rank = std::clamp<std::uint64_t>(rank, 1, n);
    std::uint64_t seen = 0;
    for (int i = 0; i < kBins; ++i) {
      seen += bin_count(i);
      if (seen >= rank) return std::clamp(bin_upper(i) - 1, lo, hi);
    }
    return hi;  // a concurrent record not yet in its bin
  }

  std::array<std::atomic<std::uint64_t>, kBins> bins_;
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::int64_t> sum_{0}, min_{0}, max_{0};
};

}  // namespace tasc::realtime
