#pragma once
// `rimud --replay LOG --epoch-csv FILE`: every epoch of a replay as one CSV row, for plots
// (rimuctl report draws its post-flight report from it) and spreadsheets. The columns:
//   t_s, epoch, in_use, parity_d, parity_threshold, sequential_evidence,
//   then per sensor k = 1..n: s<k>_state, s<k>_fault_mps2, s<k>_bias_mps2, s<k>_evidence
// t_s is seconds since the first epoch; parity_d is the per-epoch parity statistic of all
// sensors in use (whitened, (m/s^2)^2 at the reference sigma) and parity_threshold its
// detection threshold (both empty when fewer than 4 sensors leave no parity); the evidence
// columns are the sequential detector's statistics over their detection thresholds (>= 1:
// strong evidence; 0 for the epsa detectors). s<k>_state is the SensorState's number: 0 ok,
// 1 suspect, 2 faulty, 3 stale, 4 invalid (the header's comment line says so too).

#include <cstdio>
#include <cstdint>
#include <string>

#include "daemon/pipeline/pipeline.hpp"

namespace rimu::daemon {

class EpochCsv {
 public:
  // Creates (truncates) path and writes the header; throws std::runtime_error naming the
  // file when it cannot.
  EpochCsv(const std::string& path, int sensor_count);
  ~EpochCsv();
  EpochCsv(const EpochCsv&) = delete;
  EpochCsv& operator=(const EpochCsv&) = delete;

  // One row; a write error is remembered, reported by close(). No allocation.
  void write(const EpochReport& report, const fdi::HealthEngine& engine);
  // Flushes and closes; throws std::runtime_error naming the file if any write failed.
  void close();

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  int sensor_count_ = 0;
  bool have_first_ = false;
  std::int64_t first_time_ns_ = 0;
};

}  // namespace rimu::daemon
