#include "rotorlab/rt/latency_histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>
#include <random>
#include <vector>

using rotorlab::rt::LatencyHistogram;

TEST(LatencyHistogram, BucketsCoverEveryValueWithinSixPercent) {
  size_t previous = 0;
  for (uint64_t v = 0; v < (1ull << 41); v = v < 64 ? v + 1 : v + v / 7) {
    const size_t i = LatencyHistogram::Index(v);
    ASSERT_LT(i, LatencyHistogram::kBuckets);
    ASSERT_GE(i, previous) << v;  // monotone
    previous = i;
    if (v < (1ull << 40)) {
      const auto upper = static_cast<uint64_t>(LatencyHistogram::UpperEdge(i));
      ASSERT_GE(upper, v) << v;
      ASSERT_LE(static_cast<double>(upper - v), 0.0625 * static_cast<double>(v) + 1.0) << v;
      if (i > 0) {
        ASSERT_LT(static_cast<uint64_t>(LatencyHistogram::UpperEdge(i - 1)), v) << v;
      }
    }
  }
  EXPECT_EQ(LatencyHistogram::Index(1ull << 50), LatencyHistogram::kBuckets - 1);
}

TEST(LatencyHistogram, PercentilesAgainstASortedCopy) {
  auto h = std::make_unique<LatencyHistogram>();
  std::mt19937_64 rng(5);
  std::lognormal_distribution<double> latency(std::log(40'000.0), 0.6);  // ≈ 40 µs, long tail
  std::vector<int64_t> values;
  for (int i = 0; i < 100'000; ++i) {
    values.push_back(static_cast<int64_t>(latency(rng)));
    h->Record(values.back());
  }
  std::sort(values.begin(), values.end());
  const auto p = h->Snapshot();
  EXPECT_EQ(p.count, 100'000u);
  EXPECT_EQ(p.max_ns, values.back());
  auto check = [&](int64_t got, double q) {
    const int64_t exact = values[static_cast<size_t>(q * static_cast<double>(values.size())) - 1];
    EXPECT_GE(got, exact) << q;
    EXPECT_LE(static_cast<double>(got), 1.0625 * static_cast<double>(exact) + 1) << q;
  };
  check(p.p50_ns, 0.50);
  check(p.p99_ns, 0.99);
  check(p.p999_ns, 0.999);
  h->Reset();
  EXPECT_EQ(h->Snapshot().count, 0u);
  EXPECT_EQ(h->Snapshot().max_ns, 0);
}

TEST(LatencyHistogram, NegativeValuesCountAsZero) {
  LatencyHistogram h;
  h.Record(-5);
  h.Record(3);
  const auto p = h.Snapshot();
  EXPECT_EQ(p.count, 2u);
  EXPECT_EQ(p.p50_ns, 0);
  EXPECT_EQ(p.max_ns, 3);
}

// The telemetry thread snapshots while the RT thread records (run under TSan by rt_tsan_tests).
TEST(LatencyHistogram, SnapshotWhileRecording) {
  auto h = std::make_unique<LatencyHistogram>();
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (int i = 0; i < 200'000; ++i) h->Record(1000 + i % 5000);
    done = true;
  });
  uint64_t last = 0;
  while (!done.load()) {
    const auto p = h->Snapshot();
    EXPECT_GE(p.count + 1, last);  // monotone up to the one value in flight
    last = p.count;
  }
  writer.join();
  EXPECT_EQ(h->Snapshot().count, 200'000u);
}
