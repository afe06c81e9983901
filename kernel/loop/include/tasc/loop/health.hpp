// The loop's one job here: the health of one measurement over the loop's cycles, collected in
// the cycle (fixed size: no allocation, lock or syscall) and summarized after the run into
// RunResult::measurements (MeasurementHealth, simulation.hpp): valid, invalid and stale cycles,
// the largest and the median age of the valid readings, and the intervals in which it could
// not be seen.
#pragma once

#include <tasc/loop/simulation.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace tasc::loop {

class MeasurementHealthCounter {
 public:
  /// The median's histogram: ages 0 exactly (bin 0), then kBinsPerDecade logarithmic bins per
  /// decade from kMinAge to kMaxAge s (below and above: the first and the last bin). The median
  /// is the mean of the readings in its bin: within a bin's width (2.3 %), exact when every
  /// reading in that bin has the same age (a frame period's steps, a fixed latency).
  static constexpr int kBinsPerDecade = 50;
  static constexpr double kMinAge = 1e-6, kMaxAge = 1e3;
  static constexpr int kDecades = 9;  // log10(kMaxAge / kMinAge)
  static constexpr int kBins = 1 + kDecades * kBinsPerDecade;
  static constexpr int kMaxIntervals = MeasurementHealth::kMaxIntervals;

  /// One loop cycle at loop time t: the reading's validity and its age (s, of a valid reading).
  /// Real-time.
  void record(double t, bool valid, double age) noexcept {
    if (!valid) {
      ++invalid_;
      if (!was_invalid_) {  // invalid from the start, or after having been valid
        if (kept_ < kMaxIntervals)
          intervals_[static_cast<std::size_t>(kept_++)] = {t, -1}, open_kept_ = true;
        else
          ++more_, open_kept_ = false;
      }
      was_invalid_ = true;
      return;
    }
    if (was_invalid_ && open_kept_) intervals_[static_cast<std::size_t>(kept_ - 1)].to = t;
    was_invalid_ = open_kept_ = false;
    ++valid_;
    if (!(age >= 0) || !std::isfinite(age)) age = 0;  // the kernel faults such an age; not counted as one
    max_age_ = std::max(max_age_, age);
    const int b = bin(age);
    ++count_[static_cast<std::size_t>(b)];
    sum_[static_cast<std::size_t>(b)] += age;
  }

  /// This cycle's valid reading was not used by the kernel (too old). Real-time.
  void stale() noexcept { ++stale_; }

  /// The summary (not real-time: it fills the vector of intervals).
  void summarize(MeasurementHealth& h) const {
    h.valid_cycles = valid_;
    h.invalid_cycles = invalid_;
    h.stale_cycles = stale_;
    h.max_age = max_age_;
    h.median_age = median();
    h.invalid.assign(intervals_.begin(), intervals_.begin() + kept_);
    h.more_intervals = more_;
  }

  std::uint64_t valid_cycles() const noexcept { return valid_; }
  std::uint64_t invalid_cycles() const noexcept { return invalid_; }

  /// The bin of an age >= 0.
  static int bin(double age) noexcept {
    if (age <= 0) return 0;
    const double k = std::floor(std::log10(age / kMinAge) * kBinsPerDecade);
    return 1 + static_cast<int>(std::clamp(k, 0.0, static_cast<double>(kBins - 2)));
  }

 private:
  /// The lower median (the reading of rank ceil(n / 2)): the mean age of its bin.
  double median() const noexcept {
    if (valid_ == 0) return 0;
    const std::uint64_t rank = (valid_ + 1) / 2;
    std::uint64_t seen = 0;
    for (std::size_t b = 0; b < count_.size(); ++b) {
      seen += count_[b];
      if (seen >= rank) return sum_[b] / static_cast<double>(count_[b]);
    }
    return max_age_;
  }

  std::uint64_t valid_ = 0, invalid_ = 0, stale_ = 0, more_ = 0;
  double max_age_ = 0;
  bool was_invalid_ = false;  // the last cycle's reading was invalid
  bool open_kept_ = false;    // the interval it is in is kept (its `to` is still to come)
  int kept_ = 0;
  std::array<MeasurementHealth::Interval, kMaxIntervals> intervals_{};
  std::array<std::uint64_t, kBins> count_{};
  std::array<double, kBins> sum_{};
};

}  // namespace tasc::loop
