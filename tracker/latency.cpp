#include "tracker/latency.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace mother::tracker {

int LatencyHistogram::bucket_of(int64_t us) {
  if (us < kSub) return us < 0 ? 0 : int(us);
  const uint64_t v = uint64_t(us);
  const int e = 63 - std::countl_zero(v);  // floor(log2 v) >= kSubBits
  if (e >= 32) return kBuckets - 1;
  const int shift = e - kSubBits;
  return kSub + shift * kSub + int(v >> shift) - kSub;
}

int64_t LatencyHistogram::bucket_low(int b) {
  if (b < kSub) return b;
  const int k = (b - kSub) / kSub, m = (b - kSub) % kSub;
  return int64_t(kSub + m) << k;
}

int64_t LatencyHistogram::bucket_width(int b) {
  return b < kSub ? 1 : int64_t(1) << ((b - kSub) / kSub);
}

void LatencyHistogram::add(int64_t us) {
  us = std::max<int64_t>(us, 0);
  ++counts_[size_t(bucket_of(us))];
  min_ = n_ == 0 ? us : std::min(min_, us);
  max_ = n_ == 0 ? us : std::max(max_, us);
  sum_ += double(us);
  ++n_;
}

int64_t LatencyHistogram::percentile(double p) const {
  if (n_ == 0) return 0;
  p = std::clamp(p, 0.0, 100.0);
  // Nearest rank: the rank-th smallest sample, rank in 1..n.
  const uint64_t rank = std::max<uint64_t>(1, uint64_t(std::ceil(p / 100.0 * double(n_))));
  uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += counts_[size_t(b)];
    if (seen >= rank) {
      // The bucket's middle (exact for 1 µs buckets), never outside what was recorded.
      const int64_t mid = bucket_low(b) + (bucket_width(b) - 1) / 2;
      return std::clamp(mid, min_, max_);
    }
  }
  return max_;
}

LatencySummary LatencyHistogram::summary() const {
  LatencySummary s;
  s.n = n_;
  if (n_ == 0) return s;
  s.p50 = percentile(50);
  s.p95 = percentile(95);
  s.p99 = percentile(99);
  s.max = max_;
  s.min = min_;
  s.mean = sum_ / double(n_);
  return s;
}

}  // namespace mother::tracker
