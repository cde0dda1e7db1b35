// [imu], [alignment], [can], [geometry], [noise] and [fdi]: what the nodes measure and how
// FDI judges it.
#include <cmath>
#include <cstdio>
#include <string>

#include "daemon/config/config_steps.hpp"
#include "drivers/transport/node_id_map.hpp"

namespace rimu::daemon {
namespace {

// Every half-angle a cone of accelerometers is built with is a few tens of degrees; one under
// 2 degrees leaves the axes within 4 degrees of each other, where parity cannot tell a fault
// from noise, and it is what the radian value of a real cone looks like (every angle up to 90
// degrees is under 1.58 rad). So it is refused, with the degrees it would be in radians.
constexpr double kMinConeHalfAngle_deg = 2.0;

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string radian_angle_hint(double value) {
  constexpr double kDegPerRad = 57.29577951308232;
  return short_number(value) + " degrees is too narrow a cone for FDI (under " + short_number(kMinConeHalfAngle_deg) +
         "); the key is in degrees: if " + short_number(value) + " is radians, set " +
         short_number(std::round(value * kDegPerRad * 100.0) / 100.0);
}

void read_imu(const StrictTable& root, DaemonConfig& c) {
  const std::optional<StrictTable> t = child_table(root, "imu");
  if (!t) return;
  t->allow_only({"node_count", "sample_rate_hz"});
  assign_if(c.node_count, t->integer("node_count", fdi::kMinSensors, fdi::kMaxSensors));
  assign_if(c.sample_rate_hz, t->number("sample_rate_hz", closed(1.0, drivers::alignment::kMaxSampleRate_hz)));
}

void read_alignment(const StrictTable& root, DaemonConfig& c) {
  c.epoch_rate_hz = c.sample_rate_hz;
  const std::optional<StrictTable> t = child_table(root, "alignment");
  if (!t) return;
  t->allow_only({"epoch_rate_hz", "latency_budget_us", "stale_after_periods"});
  assign_if(c.epoch_rate_hz, t->number("epoch_rate_hz", closed(1.0, drivers::alignment::kMaxSampleRate_hz)));
  assign_if(c.latency_budget_us, t->integer("latency_budget_us", 0, 1'000'000));
  assign_if(c.stale_after_periods, t->integer("stale_after_periods", 1, 10'000));
  // The aligner keeps kSampleHistoryCapacity samples per node; the budget has to fit in half.
  const double budget_samples = static_cast<double>(c.latency_budget_us) * 1e-6 * c.sample_rate_hz;
  const double max_samples = static_cast<double>(drivers::alignment::kSampleHistoryCapacity) / 2.0;
  if (budget_samples > max_samples) {
    t->complain("latency_budget_us", std::to_string(c.latency_budget_us) + " us spans " +
                                         format_number(budget_samples) + " samples at " +
                                         format_number(c.sample_rate_hz) + " Hz; at most " +
                                         format_number(max_samples) + " fit the aligner's history");
  }
}

void read_can_and_geometry(const StrictTable& root, DaemonConfig& c) {
  if (const std::optional<StrictTable> t = child_table(root, "can")) {
    t->allow_only({"base_id"});
    assign_if(c.can_base_id, t->integer("base_id", 0, drivers::NodeIdMap::kMaxStandardId));
  }
  if (const std::optional<StrictTable> t = child_table(root, "geometry")) {
    t->allow_only({"cone_half_angle_deg"});
    if (assign_if(c.cone_half_angle_deg, t->number("cone_half_angle_deg", above(0.0, 90.0))) &&
        c.cone_half_angle_deg < kMinConeHalfAngle_deg) {
      t->complain("cone_half_angle_deg", radian_angle_hint(c.cone_half_angle_deg));
    }
  }
  if (const std::optional<StrictTable> t = child_table(root, "noise")) {
    t->allow_only({"sigma_mps2"});
    assign_if(c.sigma_mps2, t->number("sigma_mps2", above(0.0, 1000.0)));
  }
}

void read_fdi_names(const StrictTable& t, fdi::HealthEngineSettings& s) {
  if (const std::optional<std::string> name = t.string("detector")) {
    if (!fdi::parse_detector_kind(*name, s.detector)) {
      t.complain_about(*t.get("detector"), "detector",
                       "'" + *name + "' is not a detector (sequential, epsa, modified-epsa)");
    }
  }
}

void read_sequential(const StrictTable& fdi_table, fdi::SequentialSettings& seq) {
  const std::optional<StrictTable> q = child_table(fdi_table, "sequential");
  if (!q) return;
  q->allow_only({"false_detection_per_epoch", "consistency_probability", "decision_margin", "pair_penalty"});
  assign_if(seq.false_detection_per_epoch, q->number("false_detection_per_epoch", above(0.0, 0.5)));
  assign_if(seq.consistency_probability, q->number("consistency_probability", above(0.0, 0.5)));
  assign_if(seq.decision_margin, q->number("decision_margin", closed(0.0, 1000.0)));
  assign_if(seq.pair_penalty, q->number("pair_penalty", closed(0.0, 1000.0)));
}

void read_fdi(const StrictTable& root, DaemonConfig& c) {
  const std::optional<StrictTable> t = child_table(root, "fdi");
  if (!t) return;
  // fdi.method was read and then overwritten by fdi.detector (the detector fixes its parity
  // method): a key that changes nothing must not pass silently, nor be listed as known.
  t->allow_only(
      {"detector", "false_alarm_probability", "dsd_threshold_sigma", "persistence_k", "persistence_n",
       "flat_line_epochs", "estimate_noise_online", "bias_time_constant_epochs", "bias_limit_mps2", "sequential"},
      {{"method",
        "the parity method follows fdi.detector (sequential and epsa run EPSA, modified-epsa "
        "runs Modified-EPSA); set fdi.detector instead"}});
  fdi::HealthEngineSettings& s = c.fdi;
  read_fdi_names(*t, s);
  assign_if(s.epsa.false_alarm_probability, t->number("false_alarm_probability", above(0.0, 0.5)));
  assign_if(s.epsa.dsd_threshold_sigma, t->number("dsd_threshold_sigma", closed(0.0, 1000.0)));
  assign_if(s.persistence_k, t->integer("persistence_k", 1, 64));
  assign_if(s.persistence_n, t->integer("persistence_n", 1, 64));
  assign_if(s.flat_line_epochs, t->integer("flat_line_epochs", 0, 1'000'000));
  assign_if(s.estimate_noise_online, t->boolean("estimate_noise_online"));
  assign_if(s.bias_time_constant_epochs, t->integer("bias_time_constant_epochs", 0, 100'000'000));
  assign_if(s.bias_limit_mps2, t->number("bias_limit_mps2", above(0.0, 1000.0)));
  read_sequential(*t, s.sequential);
  if (s.persistence_k > s.persistence_n) {
    t->complain("persistence_k", std::to_string(s.persistence_k) + " is above fdi.persistence_n = " +
                                     std::to_string(s.persistence_n) + " (k of the last n epochs)");
  }
}

}  // namespace

void read_measurement_settings(const StrictTable& root, DaemonConfig& c) {
  read_imu(root, c);
  read_alignment(root, c);
  read_can_and_geometry(root, c);
  read_fdi(root, c);
}

}  // namespace rimu::daemon
