// tracker/latency.hpp — latency statistics that never allocate per sample: a fixed-size
// log-linear histogram of microseconds (HDR-histogram style) and its percentiles.
//
//   tracker::LatencyHistogram h;           // ~13 KB of counters, zeroed; no heap at all
//   h.add(1234);                            // one sample, µs (negatives count as 0)
//   tracker::LatencySummary s = h.summary();
//   // s.n, s.p50, s.p95, s.p99, s.max, s.min, s.mean (µs)
//
// Precision: exact below 128 µs (1 µs buckets); above, 128 buckets per power of two, so a
// percentile is within 0.8 % of a recorded sample (it is its bucket's middle, clamped to the
// recorded min and max; min, max and mean are exact). Samples at or above 2^32 µs (71 min)
// share the last bucket.
// Percentiles by nearest rank: pP is the (bucket of the) smallest sample with at least
// ceil(P·n/100) samples at or below it, so p50 ≤ p95 ≤ p99 ≤ max always, and with n = 1 every
// percentile is that sample.
//
// Pitfalls: not thread-safe — one writer; readers copy it under the writer's lock (it is
// trivially copyable). An empty histogram summarises to n = 0 and zeros.
#pragma once

#include <array>
#include <cstdint>

namespace mother::tracker {

struct LatencySummary {
  uint64_t n = 0;                                       // samples
  int64_t p50 = 0, p95 = 0, p99 = 0, max = 0, min = 0;  // µs
  double mean = 0;                                      // µs
};

class LatencyHistogram {
 public:
  static constexpr int kSubBits = 7;  // 128 buckets per power of two
  static constexpr int kSub = 1 << kSubBits;
  static constexpr int kBuckets = kSub + (32 - kSubBits) * kSub;  // up to 2^32 µs

  void add(int64_t us);
  void clear() { *this = LatencyHistogram(); }
  uint64_t count() const { return n_; }
  // Nearest-rank percentile, p in [0, 100]; 0 when empty.
  int64_t percentile(double p) const;
  LatencySummary summary() const;

  // The bucket a value falls in, and the values a bucket holds ([lo, lo + width)).
  static int bucket_of(int64_t us);
  static int64_t bucket_low(int b);
  static int64_t bucket_width(int b);

 private:
  std::array<uint32_t, kBuckets> counts_{};
  uint64_t n_ = 0;
  int64_t min_ = 0, max_ = 0;
  double sum_ = 0;
};

}  // namespace mother::tracker
