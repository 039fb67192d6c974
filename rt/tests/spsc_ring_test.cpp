#include "rotorlab/rt/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

using rotorlab::rt::SpscRing;

TEST(SpscRing, FifoOrderAndEmpty) {
  SpscRing<int, 8> ring;
  int out = 0;
  EXPECT_FALSE(ring.try_pop(out));
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(ring.try_push(i));
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(ring.try_pop(out));
}

TEST(SpscRing, FullRingDropsAndCounts) {
  SpscRing<int, 4> ring;
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(ring.try_push(i));
  EXPECT_FALSE(ring.try_push(99));
  EXPECT_FALSE(ring.try_push(100));
  EXPECT_EQ(ring.dropped(), 2u);
  int out = -1;
  ASSERT_TRUE(ring.try_pop(out));
  EXPECT_EQ(out, 0);  // the oldest survives; the new ones were dropped
  EXPECT_TRUE(ring.try_push(4));
}

TEST(SpscRing, WrapsAroundManyTimes) {
  SpscRing<uint64_t, 4> ring;
  uint64_t out = 0;
  for (uint64_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ring.try_push(i));
    ASSERT_TRUE(ring.try_pop(out));
    ASSERT_EQ(out, i);
  }
}

// Two threads: every element pushed is either popped exactly once, in order, or counted as dropped.
TEST(SpscRing, ConcurrentProducerConsumerLosesNothingUncounted) {
  struct Record {
    uint64_t seq;
    double payload[7];
  };
  static SpscRing<Record, 64> ring;
  constexpr uint64_t kCount = 200000;
  std::thread producer([] {
    for (uint64_t i = 0; i < kCount; ++i) {
      Record r{i, {}};
      r.payload[6] = static_cast<double>(i);
      (void)ring.try_push(r);
    }
  });
  uint64_t received = 0;
  uint64_t last = 0;
  bool first = true;
  bool in_order = true;
  bool intact = true;
  Record r{};
  while (true) {
    if (ring.try_pop(r)) {
      if (!first && r.seq <= last) in_order = false;
      if (r.payload[6] != static_cast<double>(r.seq)) intact = false;
      first = false;
      last = r.seq;
      ++received;
      if (r.seq == kCount - 1) break;
    } else if (received + ring.dropped() >= kCount) {
      break;
    }
  }
  producer.join();
  while (ring.try_pop(r)) ++received;
  EXPECT_TRUE(in_order);
  EXPECT_TRUE(intact);
  EXPECT_EQ(received + ring.dropped(), kCount);
}
