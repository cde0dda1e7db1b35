#include "daemon/app/health_outputs.hpp"

#include "daemon/json/health_json.hpp"

namespace rimu::daemon {

void HealthOutputs::write_line(const nlohmann::json& health) {
  if (lines_ == nullptr) return;
  line_ = health.dump();
  line_ += '\n';
  std::fwrite(line_.data(), 1, line_.size(), lines_);
  // A consumer reading a paced replay through a pipe sees each change as it happens.
  std::fflush(lines_);
  ++lines_written_;
}

void HealthOutputs::on_epoch(const EpochReport& report) {
  if (report.changed) {
    const nlohmann::json health = health_object(pipeline_);
    write_line(health);
    if (recorder_ != nullptr) recorder_->record_health(health);
    if (server_ != nullptr) server_->publish(health, true, report.health.epoch);
    if (journal_ != nullptr) journal_->on_health(report.health);
  } else if (server_ != nullptr && server_->wants_unchanged(report.health.epoch)) {
    server_->publish(health_object(pipeline_), false, report.health.epoch);
  }
}

void HealthOutputs::write_final() {
  const nlohmann::json health = health_object(pipeline_);
  write_line(health);
  if (recorder_ != nullptr) recorder_->record_health(health);
  // Every watcher too, changed or not: its last object is the final state.
  if (server_ != nullptr) server_->publish(health, true, pipeline_.epochs());
}

}  // namespace rimu::daemon
