#include "daemon/pipeline/latency_histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace rimu::daemon {

std::size_t LatencyHistogram::bucket_of(std::uint64_t v) {
  constexpr std::uint64_t kSub = 1U << kSubBucketBits;
  if (v < kSub) return static_cast<std::size_t>(v);
  const int exponent = static_cast<int>(std::bit_width(v)) - 1;  // v in [2^e, 2^(e+1))
  if (exponent > kMaxExponent) return kBucketCount - 1;
  const std::uint64_t sub = (v >> (exponent - kSubBucketBits)) & (kSub - 1);
  return static_cast<std::size_t>((exponent - kSubBucketBits + 1) << kSubBucketBits) + static_cast<std::size_t>(sub);
}

std::uint64_t LatencyHistogram::upper_bound_of(std::size_t bucket) {
  constexpr std::uint64_t kSub = 1U << kSubBucketBits;
  if (bucket < kSub) return bucket;
  const int exponent = static_cast<int>(bucket >> kSubBucketBits) + kSubBucketBits - 1;
  const std::uint64_t sub = bucket & (kSub - 1);
  const std::uint64_t step = std::uint64_t{1} << (exponent - kSubBucketBits);
  return (std::uint64_t{1} << exponent) + (sub + 1) * step - 1;
}

void LatencyHistogram::record(std::int64_t value_ns) {
  const std::int64_t v = std::max<std::int64_t>(value_ns, 0);
  ++buckets_[bucket_of(static_cast<std::uint64_t>(v))];
  min_ns_ = count_ == 0 ? v : std::min(min_ns_, v);
  ++count_;
  sum_ns_ += v;
  max_ns_ = std::max(max_ns_, v);
}

std::int64_t LatencyHistogram::quantile_ns(double q) const {
  if (count_ == 0) return 0;
  const double clamped = std::clamp(q, 0.0, 1.0);
  const auto rank =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(clamped * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBucketCount; ++b) {
    seen += buckets_[b];
    if (seen >= rank) return std::min<std::int64_t>(static_cast<std::int64_t>(upper_bound_of(b)), max_ns_);
  }
  return max_ns_;
}

void LatencyHistogram::cumulative_counts(std::span<const std::int64_t> bounds_ns, std::span<std::uint64_t> out) const {
  std::uint64_t seen = 0;
  std::size_t b = 0;
  for (std::size_t i = 0; i < bounds_ns.size() && i < out.size(); ++i) {
    const std::int64_t bound = bounds_ns[i];
    while (b < kBucketCount && bound >= 0 && upper_bound_of(b) <= static_cast<std::uint64_t>(bound))
      seen += buckets_[b++];
    out[i] = seen;
  }
}

}  // namespace rimu::daemon
