#include "daemon/app/epoch_csv.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace rimu::daemon {
namespace {

// A missing value is an empty field: gnuplot and spreadsheets read it as "no data".
void put_number(std::FILE* f, double v) {
  if (std::isfinite(v)) std::fprintf(f, ",%.9g", v);
  else std::fputc(',', f);
}

}  // namespace

EpochCsv::EpochCsv(const std::string& path, int sensor_count) : path_(path), sensor_count_(sensor_count) {
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot create the epoch CSV " + path + ": " + std::generic_category().message(errno));
  }
  std::fprintf(file_, "# rimud epoch CSV; s<k>_state: 0 ok, 1 suspect, 2 faulty, 3 stale, 4 invalid, 5 settling\n");
  std::fprintf(file_, "t_s,epoch,in_use,parity_d,parity_threshold,sequential_evidence");
  for (int k = 1; k <= sensor_count; ++k) {
    std::fprintf(file_, ",s%d_state,s%d_fault_mps2,s%d_bias_mps2,s%d_evidence", k, k, k, k);
  }
  std::fputc('\n', file_);
}

EpochCsv::~EpochCsv() {
  if (file_ != nullptr) std::fclose(file_);
}

void EpochCsv::write(const EpochReport& report, const fdi::HealthEngine& engine) {
  if (file_ == nullptr) return;
  const fdi::HealthStatus& h = report.health;
  if (!have_first_) {
    have_first_ = true;
    first_time_ns_ = h.time_ns;
  }
  const fdi::EpochResult& core = engine.last_epoch_result();
  const fdi::SequentialDecision& sequential = engine.last_sequential_decision();
  const bool sequential_detector = h.detector == fdi::DetectorKind::sequential;
  double evidence_max = 0.0;
  for (int k = 0; k < sensor_count_; ++k) {
    const double e = sequential.evidence[static_cast<std::size_t>(k)];
    if (std::isfinite(e)) evidence_max = std::max(evidence_max, e);
  }
  std::fprintf(file_, "%.6f,%llu,%d", static_cast<double>(h.time_ns - first_time_ns_) * 1e-9,
               static_cast<unsigned long long>(h.epoch), h.in_use.size());
  put_number(file_, core.fd_all);
  put_number(file_, core.threshold_all);
  put_number(file_, sequential_detector ? evidence_max : 0.0);
  for (int k = 0; k < sensor_count_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const fdi::SensorHealth& s = h.sensors[i];
    std::fprintf(file_, ",%d", static_cast<int>(s.state));
    put_number(file_, s.fault_estimate_mps2);
    put_number(file_, s.bias_estimate_mps2);
    put_number(file_, sequential_detector ? sequential.evidence[i] : 0.0);
  }
  std::fputc('\n', file_);
}

void EpochCsv::close() {
  if (file_ == nullptr) return;
  const bool failed = std::ferror(file_) != 0;
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (failed || closed != 0) throw std::runtime_error("writing the epoch CSV " + path_ + " failed");
}

}  // namespace rimu::daemon
