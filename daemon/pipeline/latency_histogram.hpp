#pragma once
// A latency distribution in fixed memory: log-linear buckets (16 per power of two, so a
// reported quantile is at most 6.25 % above the true one, never below), from 1 ns to about
// 18 minutes. Recording is a few instructions and never allocates, so it runs every epoch.

#include <array>
#include <cstdint>
#include <span>

namespace rimu::daemon {

class LatencyHistogram {
 public:
  static constexpr int kSubBucketBits = 4;
  static constexpr int kMaxExponent = 40;  // 2^40 ns ~ 18 min; longer values land in the last bucket
  static constexpr std::size_t kBucketCount = (kMaxExponent - kSubBucketBits + 2) << kSubBucketBits;

  void record(std::int64_t value_ns);
  void clear() { *this = LatencyHistogram{}; }

  std::uint64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_ns_; }
  std::int64_t min_ns() const { return count_ == 0 ? 0 : min_ns_; }
  double mean_ns() const { return count_ == 0 ? 0.0 : static_cast<double>(sum_ns_) / static_cast<double>(count_); }
  // The smallest bucket bound at or above the q-quantile (0 <= q <= 1), capped at max_ns();
  // 0 when nothing was recorded.
  std::int64_t quantile_ns(double q) const;
  std::int64_t sum_ns() const { return sum_ns_; }
  // For each ascending bound, the values recorded in buckets whose upper edge is at or below
  // it (Prometheus' cumulative `le` buckets): a value straddling a bound is counted at the next
  // one, so a bucket's count is never more than the values truly at or below its bound. One
  // pass over the buckets; out has bounds.size() entries.
  void cumulative_counts(std::span<const std::int64_t> bounds_ns, std::span<std::uint64_t> out) const;

 private:
  static std::size_t bucket_of(std::uint64_t v);
  static std::uint64_t upper_bound_of(std::size_t bucket);

  std::array<std::uint64_t, kBucketCount> buckets_{};
  std::uint64_t count_ = 0;
  std::int64_t sum_ns_ = 0;
  std::int64_t max_ns_ = 0;
  std::int64_t min_ns_ = 0;
};

}  // namespace rimu::daemon
