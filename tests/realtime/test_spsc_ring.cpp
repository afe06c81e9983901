// The single-producer / single-consumer ring: order, wrap-around, exact drop counts, and
// two-thread stress runs of 10^6 items (no loss when the consumer keeps up; when it does not,
// exactly the items whose push failed are missing, and the drop counter says how many).
#include <gtest/gtest.h>
#include <tasc/realtime/spsc_ring.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

namespace {

using tasc::realtime::SpscRing;

// 64 bytes whose words all derive from the sequence number: a torn or stale slot shows.
struct Item {
  std::uint64_t seq = 0;
  std::uint64_t check[7] = {};
  static Item make(std::uint64_t s) {
    Item it;
    it.seq = s;
    for (std::uint64_t k = 0; k < 7; ++k) it.check[k] = s * 0x9E3779B97F4A7C15ull + k;
    return it;
  }
  bool intact() const {
    for (std::uint64_t k = 0; k < 7; ++k)
      if (check[k] != seq * 0x9E3779B97F4A7C15ull + k) return false;
    return true;
  }
};

TEST(SpscRing, CapacityIsRoundedUpToAPowerOfTwo) {
  EXPECT_EQ(SpscRing<int>(1).capacity(), 2u);
  EXPECT_EQ(SpscRing<int>(5).capacity(), 8u);
  EXPECT_EQ(SpscRing<int>(4096).capacity(), 4096u);
}

TEST(SpscRing, FifoOrderAcrossManyWrapArounds) {
  SpscRing<Item> ring(8);
  std::uint64_t next_in = 0, next_out = 0;
  for (int round = 0; round < 1000; ++round) {
    const int n = 1 + round % 8;  // 1..8 items, up to full
    for (int i = 0; i < n; ++i) ASSERT_TRUE(ring.try_push(Item::make(next_in++)));
    EXPECT_EQ(ring.size_approx(), static_cast<std::size_t>(n));
    Item out;
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(ring.try_pop(out));
      ASSERT_EQ(out.seq, next_out++);
      ASSERT_TRUE(out.intact());
    }
    EXPECT_FALSE(ring.try_pop(out));
  }
  EXPECT_EQ(ring.dropped(), 0u);
  EXPECT_EQ(ring.pushed(), next_in);
}

TEST(SpscRing, FullRingDropsAndCountsExactly) {
  SpscRing<Item> ring(16);
  int accepted = 0;
  for (std::uint64_t s = 0; s < 16 + 37; ++s) accepted += ring.try_push(Item::make(s)) ? 1 : 0;
  EXPECT_EQ(accepted, 16);
  EXPECT_EQ(ring.dropped(), 37u);
  EXPECT_EQ(ring.pushed(), 16u);
  EXPECT_EQ(ring.claim(), nullptr);  // a claim on a full ring is a drop too
  EXPECT_EQ(ring.dropped(), 38u);
  // The oldest items are kept, the newest dropped; after one pop there is room for one.
  Item out;
  ASSERT_TRUE(ring.try_pop(out));
  EXPECT_EQ(out.seq, 0u);
  EXPECT_TRUE(ring.try_push(Item::make(1000)));
  EXPECT_FALSE(ring.try_push(Item::make(1001)));
  EXPECT_EQ(ring.dropped(), 39u);
  std::uint64_t expect = 1;
  while (ring.try_pop(out)) {
    EXPECT_EQ(out.seq, expect == 16 ? 1000u : expect);
    ++expect;
  }
  EXPECT_EQ(expect, 17u);
}

TEST(SpscRing, ClaimAndCommitFillInPlace) {
  SpscRing<Item> ring(4);
  Item* slot = ring.claim();
  ASSERT_NE(slot, nullptr);
  *slot = Item::make(7);
  EXPECT_EQ(ring.front(), nullptr);  // not visible before commit
  ring.commit();
  const Item* f = ring.front();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->seq, 7u);
  ring.release();
  EXPECT_EQ(ring.front(), nullptr);
}

constexpr std::uint64_t kItems = 1'000'000;

TEST(SpscRing, TwoThreadsNoLossWhenTheConsumerKeepsUp) {
  // The producer never blocks; it only runs ahead by at most 256 items (a consumer that
  // keeps up), so no push may fail and every item arrives once, in order, intact.
  SpscRing<Item> ring(1024);
  std::atomic<std::uint64_t> consumed{0};
  std::uint64_t bad = 0, out_of_order = 0;
  std::thread consumer([&] {
    std::uint64_t expect = 0;
    Item it;
    while (expect < kItems) {
      if (!ring.try_pop(it)) {
        std::this_thread::yield();
        continue;
      }
      if (!it.intact()) ++bad;
      if (it.seq != expect) ++out_of_order;
      expect = it.seq + 1;
      consumed.store(expect, std::memory_order_release);
    }
  });
  std::uint64_t failed = 0;
  for (std::uint64_t s = 0; s < kItems; ++s) {
    while (s - consumed.load(std::memory_order_acquire) >= 256) std::this_thread::yield();
    if (!ring.try_push(Item::make(s))) ++failed;
  }
  consumer.join();
  EXPECT_EQ(failed, 0u);
  EXPECT_EQ(ring.dropped(), 0u);
  EXPECT_EQ(ring.pushed(), kItems);
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(consumed.load(), kItems);
}

TEST(SpscRing, TwoThreadsExactDropCountsWhenTheConsumerFallsBehind) {
  // The producer pushes 10^6 items as fast as it can; the consumer is slow. The items that
  // arrive and the items whose push failed must be exact complements, and dropped() must
  // equal the number of failed pushes.
  SpscRing<Item> ring(64);
  std::vector<char> sent_ok(kItems, 0), received(kItems, 0);
  std::atomic<bool> producer_done{false};
  std::uint64_t bad = 0, not_increasing = 0, got = 0;
  std::thread consumer([&] {
    std::uint64_t last = 0;
    bool first = true;
    Item it;
    for (;;) {
      const bool done = producer_done.load(std::memory_order_acquire);
      bool any = false;
      while (ring.try_pop(it)) {
        any = true;
        if (!it.intact() || it.seq >= kItems) {
          ++bad;
          continue;
        }
        if (!first && it.seq <= last) ++not_increasing;
        first = false;
        last = it.seq;
        received[it.seq] = 1;
        ++got;
        if (got % 64 == 0) {  // fall behind: a slow consumer
          const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(20);
          while (std::chrono::steady_clock::now() < until) {
          }
        }
      }
      if (done && !any) break;
    }
  });
  std::uint64_t failed = 0;
  for (std::uint64_t s = 0; s < kItems; ++s) {
    if (ring.try_push(Item::make(s)))
      sent_ok[s] = 1;
    else
      ++failed;
  }
  producer_done.store(true, std::memory_order_release);
  consumer.join();
  EXPECT_GT(failed, 0u) << "the consumer never fell behind: this run tests nothing about drops";
  EXPECT_EQ(ring.dropped(), failed);
  EXPECT_EQ(ring.pushed() + ring.dropped(), kItems);
  EXPECT_EQ(got + failed, kItems);
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(not_increasing, 0u);
  std::uint64_t mismatched = 0;
  for (std::uint64_t s = 0; s < kItems; ++s) mismatched += sent_ok[s] != received[s];
  EXPECT_EQ(mismatched, 0u);
}

}  // namespace
