#pragma once
// Fixed-memory log-linear histogram of durations [ns] (HdrHistogram's layout, simplified): exact
// below 16 ns, then 16 linear sub-buckets per power of two, so any value is placed within 6.25 %
// of itself, from 0 to 2^40 ns (18 min; larger values land in the last bucket). 592 counters,
// 4.7 KiB; no allocation, ever. Percentiles are read as the upper edge of their bucket, so they
// err high by at most 6.25 % (the max is exact).
//
// @concurrent Record() and Reset(): one writer thread (the RT thread). Snapshot(): any thread,
// concurrently with the writer; it sees every counter at some recent value (relaxed atomics), so
// a snapshot taken mid-update may be off by the one value being recorded.

#include <array>
#include <atomic>
#include <cstdint>

namespace rotorlab::rt {

struct Percentiles {
  uint64_t count = 0;
  int64_t p50_ns = 0, p99_ns = 0, p999_ns = 0, max_ns = 0;
};

class LatencyHistogram {
 public:
  static constexpr int kSubBits = 4;
  static constexpr int kSub = 1 << kSubBits;  // sub-buckets per octave
  static constexpr int kMaxExponent = 39;     // 2^39 ≤ v < 2^40 is the last octave
  static constexpr size_t kBuckets = static_cast<size_t>((kMaxExponent - kSubBits + 2) * kSub);

  /// Realtime-safe, wait-free: two relaxed stores.
  void Record(int64_t value_ns) noexcept {
    const uint64_t v = value_ns < 0 ? 0 : static_cast<uint64_t>(value_ns);
    auto& c = counts_[Index(v)];
    c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);  // single writer: no RMW needed
    if (static_cast<int64_t>(v) > max_.load(std::memory_order_relaxed)) max_.store(static_cast<int64_t>(v), std::memory_order_relaxed);
    total_.store(total_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }

  /// Realtime-safe: 593 relaxed stores (≈ 1 µs). Writer thread only.
  void Reset() noexcept {
    for (auto& c : counts_) c.store(0, std::memory_order_relaxed);
    max_.store(0, std::memory_order_relaxed);
    total_.store(0, std::memory_order_relaxed);
  }

  /// Realtime-safe (one pass over the counters, no allocation). Any thread.
  [[nodiscard]] Percentiles Snapshot() const noexcept {
    Percentiles p;
    std::array<uint64_t, kBuckets> counts{};
    for (size_t i = 0; i < kBuckets; ++i) {
      counts[i] = counts_[i].load(std::memory_order_relaxed);
      p.count += counts[i];
    }
    p.max_ns = max_.load(std::memory_order_relaxed);
    if (p.count == 0) return p;
    // The smallest bucket whose cumulative count reaches q·count (rank rounded up).
    auto at = [&](double q) {
      const auto rank = static_cast<uint64_t>(q * static_cast<double>(p.count) + 0.999999);
      uint64_t cumulative = 0;
      for (size_t i = 0; i < kBuckets; ++i) {
        cumulative += counts[i];
        if (cumulative >= rank) return std::min(UpperEdge(i), p.max_ns);
      }
      return p.max_ns;
    };
    p.p50_ns = at(0.50);
    p.p99_ns = at(0.99);
    p.p999_ns = at(0.999);
    return p;
  }

  [[nodiscard]] uint64_t count() const noexcept { return total_.load(std::memory_order_relaxed); }

  /// The bucket of a value, and the largest value in a bucket. Exposed for tests.
  static constexpr size_t Index(uint64_t v) noexcept {
    if (v < static_cast<uint64_t>(kSub)) return static_cast<size_t>(v);
    int e = 63 - __builtin_clzll(v);  // floor(log2 v) ≥ kSubBits
    if (e > kMaxExponent) return kBuckets - 1;
    const auto sub = static_cast<size_t>((v >> (e - kSubBits)) & (kSub - 1));
    return static_cast<size_t>(e - kSubBits + 1) * kSub + sub;
  }
  static constexpr int64_t UpperEdge(size_t index) noexcept {
    if (index < static_cast<size_t>(kSub)) return static_cast<int64_t>(index);
    const int e = static_cast<int>(index / kSub) + kSubBits - 1;
    const auto sub = static_cast<int64_t>(index % kSub);
    return ((kSub + sub + 1) << (e - kSubBits)) - 1;
  }

 private:
  std::array<std::atomic<uint64_t>, kBuckets> counts_{};
  std::atomic<int64_t> max_{0};
  std::atomic<uint64_t> total_{0};
};

}  // namespace rotorlab::rt
