// The fixed-bin timing histogram: bin layout, exact min/max/mean, percentiles within one
// bin (1/64) of the exact ones and never below them, readable while another thread records,
// and no allocation when recording.
#include <gtest/gtest.h>
#include <tasc/realtime/timing_stats.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <thread>
#include <vector>

#include <tasc/realtime/allocation_counter.hpp>

namespace {

using tasc::realtime::TimingHistogram;

TEST(TimingHistogram, BinsTileTheRangeWithoutGapsAndAtMostOneSixtyFourthWide) {
  EXPECT_EQ(TimingHistogram::bin_of(0), 0);
  EXPECT_EQ(TimingHistogram::bin_of(63), 63);
  EXPECT_EQ(TimingHistogram::bin_of(64), 64);
  EXPECT_EQ(TimingHistogram::bin_of(-5), 0);
  for (int i = 0; i + 1 < TimingHistogram::kBins; ++i) {
    ASSERT_EQ(TimingHistogram::bin_upper(i), TimingHistogram::bin_lower(i + 1)) << i;
    ASSERT_EQ(TimingHistogram::bin_of(TimingHistogram::bin_lower(i)), i) << i;
    ASSERT_EQ(TimingHistogram::bin_of(TimingHistogram::bin_upper(i) - 1), i) << i;
    const double width = static_cast<double>(TimingHistogram::bin_upper(i) - TimingHistogram::bin_lower(i));
    if (i >= 64) {
      ASSERT_LE(width / static_cast<double>(TimingHistogram::bin_lower(i)), 1.0 / 64 + 1e-12) << i;
    }
  }
  // Far beyond the range: the last bin.
  EXPECT_EQ(TimingHistogram::bin_of(std::int64_t{1} << 50), TimingHistogram::kBins - 1);
}

TEST(TimingHistogram, SummaryOfAKnownDistribution) {
  auto h = std::make_unique<TimingHistogram>();
  // 1000 values 1000, 2000, ..., 1'000'000 ns (1 us .. 1 ms).
  std::vector<std::int64_t> v;
  for (int i = 1; i <= 1000; ++i) v.push_back(1000LL * i);
  std::shuffle(v.begin(), v.end(), std::mt19937_64(3));
  for (auto x : v) h->record(x);
  const auto s = h->summary();
  EXPECT_EQ(s.count, 1000u);
  EXPECT_EQ(s.min, 1000);
  EXPECT_EQ(s.max, 1'000'000);
  EXPECT_DOUBLE_EQ(s.mean, 500'500.0);
  // Exact: median (rank 500) 500 us, p99 (rank 990) 990 us, p99.9 (rank 999) 999 us.
  const auto near = [](std::int64_t got, std::int64_t exact) {
    return got >= exact && static_cast<double>(got - exact) <= exact / 64.0 + 1;
  };
  EXPECT_TRUE(near(s.median, 500'000)) << s.median;
  EXPECT_TRUE(near(s.p99, 990'000)) << s.p99;
  EXPECT_TRUE(near(s.p999, 999'000)) << s.p999;
  EXPECT_EQ(h->percentile(1.0), 1'000'000);
  EXPECT_EQ(h->percentile(0.0), 1000);
}

TEST(TimingHistogram, PercentilesOfASkewedDistributionSeeTheTail) {
  TimingHistogram h;
  for (int i = 0; i < 9990; ++i) h.record(20'000);   // 20 us
  for (int i = 0; i < 10; ++i) h.record(5'000'000);  // ten 5 ms outliers: 0.1 %
  const auto s = h.summary();
  EXPECT_LE(s.median, 20'000 + 20'000 / 64);
  EXPECT_GE(s.median, 20'000);
  EXPECT_LE(s.p99, 20'000 + 20'000 / 64);      // rank 9900 is still 20 us
  EXPECT_LE(s.p999, 20'000 + 20'000 / 64);     // rank 9990: the last 20 us value
  EXPECT_EQ(h.percentile(0.9991), 5'000'000);  // rank 9991: the first outlier (clamped to max)
  EXPECT_EQ(s.max, 5'000'000);
}

TEST(TimingHistogram, EmptyAndReset) {
  TimingHistogram h;
  auto s = h.summary();
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.max, 0);
  h.record(123);
  EXPECT_EQ(h.summary().min, 123);
  h.reset();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.min(), 0);
}

TEST(TimingHistogram, RecordingDoesNotAllocate) {
  auto h = std::make_unique<TimingHistogram>();
  long allocations = 0;
  {
    tasc::realtime::AllocationGuard guard;
    for (std::int64_t i = 0; i < 100'000; ++i) h->record(i * 7919 % 3'000'000);
    allocations = guard.allocations() + guard.deallocations();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(h->count(), 100'000u);
}

TEST(TimingHistogram, ReadableWhileAnotherThreadRecords) {
  auto h = std::make_unique<TimingHistogram>();
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (int i = 0; i < 2'000'000; ++i) h->record(1000 + i % 1000);
    done = true;
  });
  std::uint64_t last = 0, reads = 0, went_back = 0, out_of_range = 0;
  while (!done) {
    const auto s = h->summary();
    if (s.count < last) ++went_back;
    last = s.count;
    if (s.count > 0 && (s.median < 1000 || s.median > 2000 || s.max > 1999)) ++out_of_range;
    ++reads;
  }
  writer.join();
  EXPECT_GT(reads, 0u);
  EXPECT_EQ(went_back, 0u);
  EXPECT_EQ(out_of_range, 0u);
  EXPECT_EQ(h->count(), 2'000'000u);
}

}  // namespace
