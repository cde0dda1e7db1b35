#include "daemon/json/health_json.hpp"

#include <cmath>

#include "daemon/json/setup_json.hpp"
#include "daemon/protocol/health_protocol.hpp"
#include "replay/iso_time.hpp"

namespace rimu::daemon {
namespace {

using nlohmann::json;

// Pipeline times in the wall clock's terms (Pipeline::wall_time_ns); 0 is "never".
json time_or_null(const Pipeline& p, std::int64_t ns) {
  return ns == 0 ? json(nullptr) : json(replay::iso_time_string(p.wall_time_ns(ns)));
}

json frame_counts(const drivers::FrameCounts& f) {
  return json{{"samples", f.samples},
              {"error_frames", f.error_frames},
              {"fd_frames", f.fd_frames},
              {"remote_frames", f.remote_frames},
              {"extended_frames", f.extended_frames},
              {"unknown_id", f.unknown_id},
              {"wrong_length", f.wrong_length},
              {"reserved_bit_set", f.reserved_bit_set},
              {"no_value", f.no_value}};
}

void add(drivers::FrameCounts& sum, const drivers::FrameCounts& f) {
  sum.samples += f.samples;
  sum.error_frames += f.error_frames;
  sum.fd_frames += f.fd_frames;
  sum.remote_frames += f.remote_frames;
  sum.extended_frames += f.extended_frames;
  sum.unknown_id += f.unknown_id;
  sum.wrong_length += f.wrong_length;
  sum.reserved_bit_set += f.reserved_bit_set;
  sum.no_value += f.no_value;
}

json bus_state(const Pipeline& p, const drivers::BusState& b) {
  return json{{"error_warning", b.error_warning},
              {"error_passive", b.error_passive},
              {"bus_off", b.bus_off},
              {"error_frames", b.error_frames},
              {"warning_entries", b.warning_entries},
              {"passive_entries", b.passive_entries},
              {"bus_off_entries", b.bus_off_entries},
              {"restarts", b.restarts},
              {"rx_overflows", b.rx_overflows},
              {"tx_overflows", b.tx_overflows},
              {"tx_timeouts", b.tx_timeouts},
              {"lost_arbitrations", b.lost_arbitrations},
              {"protocol_violations", b.protocol_violations},
              {"transceiver_faults", b.transceiver_faults},
              {"missing_acks", b.missing_acks},
              {"bus_errors", b.bus_errors},
              {"tx_error_count", b.tx_error_count},
              {"rx_error_count", b.rx_error_count},
              {"last_error_frame", time_or_null(p, b.last_error_frame_ns)},
              {"last_change", time_or_null(p, b.last_change_ns)}};
}

json latency(const LatencyHistogram& h) {
  const auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1000.0; };
  return json{{"count", h.count()},
              {"mean_us", h.mean_ns() / 1000.0},
              {"p50_us", us(h.quantile_ns(0.50))},
              {"p99_us", us(h.quantile_ns(0.99))},
              {"max_us", us(h.max_ns())}};
}

json bus_summary(const Pipeline& p) {
  json sources = json::array();
  for (std::size_t i = 0; i < p.sources().size(); ++i) {
    const SourceView& v = p.sources()[i];
    sources.push_back(json{{"name", v.name},
                           {"state", v.source != nullptr ? drivers::to_string(v.status.state) : "up"},
                           {"level", to_string(p.bus_level(i))},
                           {"error", v.status.error}});
  }
  return json{{"state", to_string(p.bus_level())}, {"sources", std::move(sources)}};
}

}  // namespace

json health_object(const Pipeline& p) {
  const fdi::HealthStatus& h = p.health();
  const bool known = p.has_health();
  const int n = p.config().node_count;
  json sensors = json::array();
  for (int k = 0; k < n; ++k) {
    const fdi::SensorHealth& s = h.sensors[static_cast<std::size_t>(k)];
    if (!known) {  // no epoch yet: not judged, as the engine's own first state
      sensors.push_back(json{{"id", k + 1},
                             {"state", fdi::to_string(fdi::SensorState::settling)},
                             {"reason", fdi::to_string(fdi::HealthReason::not_judged)},
                             {"since", nullptr},
                             {"fault_estimate", 0.0},
                             {"fault_sigma", 0.0},
                             {"onset", nullptr},
                             {"bias_estimate", 0.0},
                             {"confidence", 0.0},
                             {"in_use", false},
                             {"isolations", 0}});
      continue;
    }
    sensors.push_back(json{{"id", k + 1},
                           {"state", fdi::to_string(s.state)},
                           {"reason", fdi::to_string(s.reason)},
                           {"since", time_or_null(p, s.since_ns)},
                           {"fault_estimate", s.fault_estimate_mps2},
                           {"fault_sigma", s.fault_sigma_mps2},
                           {"onset", time_or_null(p, s.onset_ns)},
                           {"bias_estimate", s.bias_estimate_mps2},
                           {"confidence", s.confidence},
                           {"in_use", s.in_use},
                           {"isolations", s.isolations}});
  }
  json isolated_now = json::array();
  for (int k : h.isolated_this_epoch) isolated_now.push_back(k + 1);
  json force = nullptr;
  json force_sigma = nullptr;
  if (known && h.specific_force_valid) {
    force = json::array({h.specific_force_mps2.x(), h.specific_force_mps2.y(), h.specific_force_mps2.z()});
    force_sigma = json::array();
    for (int i = 0; i < 3; ++i) force_sigma.push_back(std::sqrt(std::max(0.0, h.specific_force_covariance(i, i))));
  }
  return json{
      {protocol::kClassKey, protocol::kClassHealth},
      {"time", known ? json(replay::iso_time_string(p.wall_time_ns(h.time_ns))) : json(nullptr)},
      {"epoch", known ? h.epoch : 0},
      {"detector", fdi::to_string(p.config().fdi.detector)},
      {"method", fdi::to_string(fdi::parity_method_of(p.config().fdi.detector))},
      {"sensors", std::move(sensors)},
      {"fault",
       {{"capability", fdi::to_string(known ? h.capability : fdi::FdiCapability::settling)},
        {"not_isolable", h.fault_present_not_isolable},
        {"last_class", fdi::to_string(h.last_isolation)},
        {"isolated_now", std::move(isolated_now)},
        {"isolations", h.isolations_total}}},
      {"specific_force", std::move(force)},
      {"specific_force_sigma", std::move(force_sigma)},
      {"bus", bus_summary(p)},
      {"warnings", setup_warnings_json(p)},
  };
}

json stats_object(const Pipeline& p) {
  const drivers::alignment::EpochAligner& a = p.aligner();
  drivers::FrameCounts total;
  std::uint64_t kernel_drops = 0;
  std::uint64_t malformed = 0;
  std::uint64_t truncated = 0;
  json sources = json::array();
  for (std::size_t i = 0; i < p.sources().size(); ++i) {
    const SourceView& v = p.sources()[i];
    const drivers::SourceTraffic& t = p.router().traffic().at(i);
    add(total, t.frames);
    json s{{"name", v.name},
           {"frames", frame_counts(t.frames)},
           {"foreign_samples", t.foreign_samples},
           {"bus", bus_state(p, t.bus)},
           {"level", to_string(p.bus_level(i))}};
    if (v.source != nullptr) {
      const drivers::SourceCounters& c = v.source->counters();
      kernel_drops += c.kernel_drops;
      malformed += c.malformed;
      truncated += c.truncated;
      s["state"] = drivers::to_string(v.status.state);
      s["error"] = v.status.error;
      s["received"] = c.frames;
      s["bytes"] = c.bytes;
      s["kernel_drops"] = c.kernel_drops;
      s["malformed"] = c.malformed;
      s["truncated"] = c.truncated;
      s["opens"] = c.opens;
      s["failures"] = c.failures;
    }
    sources.push_back(std::move(s));
  }
  json nodes = json::array();
  std::uint64_t missing = 0;
  std::uint64_t lost = 0;
  std::uint64_t overruns = 0;
  for (int k = 1; k <= p.config().node_count; ++k) {
    const drivers::alignment::NodeAlignmentStats s = a.node_stats(k);
    missing += s.missing_epochs;
    lost += s.lost;
    overruns += s.history_overruns;
    nodes.push_back(json{{"id", k},
                         {"samples", s.samples},
                         {"lost", s.lost},
                         {"duplicates", s.duplicates},
                         {"out_of_order", s.out_of_order},
                         {"reboots", s.reboots},
                         {"sequence_errors", s.sequence_errors},
                         {"invalid_samples", s.invalid_samples},
                         {"flagged_samples", s.flagged_samples},
                         {"clock_steps", s.clock_steps},
                         {"history_overruns", s.history_overruns},
                         {"late", s.late},
                         {"fresh_epochs", s.fresh_epochs},
                         {"missing_epochs", s.missing_epochs},
                         {"stale_epochs", s.stale_epochs},
                         {"invalid_epochs", s.invalid_epochs},
                         {"foreign_samples", p.router().foreign_samples_of_node(k)},
                         {"clock",
                          {{"valid", s.clock_valid},
                           {"settled", s.clock_settled},
                           {"offset_ns", s.clock_offset_ns},
                           {"drift_ppm", s.clock_drift_ppm}}}});
  }
  const drivers::alignment::AlignerStats& as = a.stats();
  return json{
      {protocol::kClassKey, protocol::kClassStats},
      {"time", p.has_health() ? json(replay::iso_time_string(p.wall_time_ns(p.health().time_ns))) : json(nullptr)},
      {"epochs", p.epochs()},
      {"health_changes", p.health_changes()},
      {"epochs_skipped", as.epochs_skipped},
      {"grid_resyncs", as.grid_resyncs},
      {"frames", {{"total", frame_counts(total)}, {"not_samples", total.not_samples()}}},
      {"drops",
       {{"kernel", kernel_drops},
        {"malformed", malformed},
        {"truncated", truncated},
        {"lost_samples", lost},
        {"history_overruns", overruns},
        {"unknown_source", p.router().frames_from_unknown_source()},
        {"unknown_node_samples", as.unknown_node_samples}}},
      {"missing", missing},
      {"sources", std::move(sources)},
      {"bus", bus_summary(p)},
      {"nodes", std::move(nodes)},
      {"setup", setup_stats_json(p)},
      {"latency", {{"alignment_wait", latency(p.alignment_wait())}, {"receipt_to_push", latency(p.push_latency())}}},
  };
}

}  // namespace rimu::daemon
