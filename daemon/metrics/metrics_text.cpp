#include "daemon/metrics/metrics_text.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <initializer_list>

#include "drivers/alignment/aligned_epoch.hpp"
#include "fdi/health/health_status.hpp"

namespace rimu::daemon::metrics {
namespace {

// Index into kFamilies; the order is the page's order.
enum Family : std::size_t {
  build,
  epochs,
  health_changes,
  isolations,
  fdi_capability,
  fault_not_isolable,
  sensor_state,
  sensor_confidence,
  sensor_fault_estimate,
  sensor_bias_estimate,
  sensor_in_use,
  sensor_isolations,
  sensor_epochs,
  sensor_lost_samples,
  source_up,
  bus_state,
  bus_error_frames,
  frames,
  samples,
  frames_ignored,
  kernel_drops,
  malformed,
  epoch_latency,
  alignment_wait,
  scrapes,
  refused_connections,
  rejected_requests,
  kFamilyCount
};

constexpr std::array<MetricFamily, kFamilyCount> kFamilies{{
    {"rimud_build", MetricType::info, "", "version, detector", "rimud's version and the detector it runs."},
    {"rimud_epochs", MetricType::counter, "", "", "Epochs the health engine has processed."},
    {"rimud_health_changes", MetricType::counter, "", "",
     "Epochs whose health differed from the one before (a HEALTH push)."},
    {"rimud_isolations", MetricType::counter, "", "", "Sensors isolated as faulty, all sensors together."},
    {"rimud_fdi_capability", MetricType::gauge, "", "capability",
     "1 for the fault detection and isolation the sensors in use still allow, 0 for the others."},
    {"rimud_fault_not_isolable", MetricType::gauge, "", "",
     "1 while a fault is detected that the sensors in use cannot locate."},
    {"rimud_sensor_state", MetricType::gauge, "", "sensor, node, state",
     "1 for the sensor's health state (ok, suspect, faulty, stale, invalid, settling), 0 for the others."},
    {"rimud_sensor_confidence", MetricType::gauge, "", "sensor, node",
     "How sure the engine is of the sensor's state, 0 to 1."},
    {"rimud_sensor_fault_estimate_meters_per_second_squared", MetricType::gauge, "meters_per_second_squared",
     "sensor, node", "Latest least-squares fault magnitude of the sensor (0 when none)."},
    {"rimud_sensor_bias_estimate_meters_per_second_squared", MetricType::gauge, "meters_per_second_squared",
     "sensor, node", "Tracked slow bias of the sensor, subtracted before FDI (0: tracking off)."},
    {"rimud_sensor_in_use", MetricType::gauge, "", "sensor, node",
     "1 if the sensor took part in the last epoch's FDI."},
    {"rimud_sensor_isolations", MetricType::counter, "", "sensor, node",
     "Times the sensor was isolated as faulty (a reset allows more than one)."},
    {"rimud_sensor_epochs", MetricType::counter, "", "sensor, node, kind",
     "Epochs by what the sensor was in them: in_use, suspect, missing (no value), stale, invalid."},
    {"rimud_sensor_lost_samples", MetricType::counter, "", "sensor, node",
     "Samples of the node lost on the way (counter and timestamp gaps)."},
    {"rimud_source_up", MetricType::gauge, "", "source", "1 while the frame source is open and delivering."},
    {"rimud_bus_state", MetricType::gauge, "", "source, state",
     "1 for the bus state of the source (ok, error_warning, error_passive, bus_off, down), 0 for the others."},
    {"rimud_bus_error_frames", MetricType::counter, "", "source", "CAN error frames received on the source."},
    {"rimud_frames", MetricType::counter, "", "source", "Frames the source delivered."},
    {"rimud_samples", MetricType::counter, "", "source", "Frames decoded into a sensor sample."},
    {"rimud_frames_ignored", MetricType::counter, "", "source, reason",
     "Frames that carried no node's sample, by reason: unknown_id, wrong_length, error_frame, fd, remote, extended."},
    {"rimud_kernel_drops", MetricType::counter, "", "source",
     "Frames the kernel's socket queue dropped (SO_RXQ_OVFL)."},
    {"rimud_malformed", MetricType::counter, "", "source", "Datagrams or lines the source read that were not a frame."},
    {"rimud_epoch_latency_seconds", MetricType::histogram, "seconds", "le",
     "From the frame (or deadline) that completed an epoch to its HEALTH being pushed; live only."},
    {"rimud_alignment_wait_seconds", MetricType::histogram, "seconds", "le",
     "How long epochs waited for their last node before the latency budget ran out."},
    {"rimud_metrics_scrapes", MetricType::counter, "", "", "GET /metrics requests answered."},
    {"rimud_metrics_refused_connections", MetricType::counter, "", "",
     "Connections closed at once because the endpoint's connection limit was reached."},
    {"rimud_metrics_rejected_requests", MetricType::counter, "", "",
     "Requests answered 4xx or closed for size or time."},
}};

// Bounds of the latency histograms' `le` buckets, in ns.
constexpr std::array<std::int64_t, 16> kLatencyBounds_ns{
    10'000,    25'000,     50'000,     100'000,    250'000,     500'000,     1'000'000,   2'500'000,
    5'000'000, 10'000'000, 25'000'000, 50'000'000, 100'000'000, 250'000'000, 500'000'000, 1'000'000'000};

struct Label {
  std::string_view name;
  std::string_view value;
};

class PageWriter {
 public:
  PageWriter(TextFormat format, std::string& out) : format_(format), out_(out) {}

  void family(Family id) {
    const MetricFamily& f = kFamilies[id];
    const std::string_view type = format_ == TextFormat::prometheus_0_0_4 && f.type == MetricType::info
                                      ? std::string_view("gauge")
                                      : to_string(f.type);
    out_ += "# HELP ";
    exposed_name(f);
    out_ += ' ';
    out_ += f.help;
    out_ += "\n# TYPE ";
    exposed_name(f);
    out_ += ' ';
    out_ += type;
    out_ += '\n';
    if (format_ == TextFormat::openmetrics && !f.unit.empty()) {
      out_ += "# UNIT ";
      out_ += f.name;
      out_ += ' ';
      out_ += f.unit;
      out_ += '\n';
    }
  }

  template <typename Value>
  void sample(Family id, std::string_view suffix, std::initializer_list<Label> labels, Value value,
              const Label* extra = nullptr) {
    out_ += kFamilies[id].name;
    out_ += suffix;
    if (labels.size() != 0 || extra != nullptr) {
      out_ += '{';
      bool first = true;
      const auto put = [&](const Label& l) {
        if (!first) out_ += ',';
        first = false;
        out_ += l.name;
        out_ += "=\"";
        escaped(l.value);
        out_ += '"';
      };
      for (const Label& l : labels) put(l);
      if (extra != nullptr) put(*extra);
      out_ += '}';
    }
    out_ += ' ';
    number(value);
    out_ += '\n';
  }

  void end() {
    if (format_ == TextFormat::openmetrics) out_ += "# EOF\n";
  }

  void number(std::uint64_t v) {
    std::array<char, 24> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
    out_.append(buf.data(), r.ptr);
  }
  void number(double v) {
    if (std::isnan(v)) {
      out_ += "NaN";
    } else if (std::isinf(v)) {
      out_ += v > 0 ? "+Inf" : "-Inf";
    } else {
      std::array<char, 32> buf{};
      const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v);
      out_.append(buf.data(), r.ptr);
    }
  }
  void number(int v) { number(static_cast<std::uint64_t>(v < 0 ? 0 : v)); }
  void number(bool v) { out_ += v ? '1' : '0'; }

 private:
  // 0.0.4 has no family names apart from the samples': a counter's is its _total sample's.
  void exposed_name(const MetricFamily& f) {
    out_ += f.name;
    if (format_ == TextFormat::prometheus_0_0_4 && f.type == MetricType::counter) out_ += "_total";
    if (format_ == TextFormat::prometheus_0_0_4 && f.type == MetricType::info) out_ += "_info";
  }
  void escaped(std::string_view value) {
    for (const char c : value) {
      if (c == '\\') {
        out_ += "\\\\";
      } else if (c == '"') {
        out_ += "\\\"";
      } else if (c == '\n') {
        out_ += "\\n";
      } else {
        out_ += c;
      }
    }
  }

  TextFormat format_;
  std::string& out_;
};

constexpr std::array<fdi::SensorState, 6> kStates{fdi::SensorState::ok,      fdi::SensorState::suspect,
                                                  fdi::SensorState::faulty,  fdi::SensorState::stale,
                                                  fdi::SensorState::invalid, fdi::SensorState::settling};
constexpr std::array<fdi::FdiCapability, 5> kCapabilities{
    fdi::FdiCapability::single_and_double, fdi::FdiCapability::single_only, fdi::FdiCapability::detection_only,
    fdi::FdiCapability::none, fdi::FdiCapability::settling};
constexpr std::array<BusLevel, 5> kBusLevels{BusLevel::ok, BusLevel::error_warning, BusLevel::error_passive,
                                             BusLevel::bus_off, BusLevel::down};

void histogram(PageWriter& w, Family id, const LatencyHistogram& h) {
  w.family(id);
  std::array<std::uint64_t, kLatencyBounds_ns.size()> counts{};
  h.cumulative_counts(kLatencyBounds_ns, counts);
  for (std::size_t i = 0; i < kLatencyBounds_ns.size(); ++i) {
    std::array<char, 32> buf{};
    const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), static_cast<double>(kLatencyBounds_ns[i]) * 1e-9);
    const Label le{"le", std::string_view(buf.data(), static_cast<std::size_t>(r.ptr - buf.data()))};
    w.sample(id, "_bucket", {}, counts[i], &le);
  }
  const Label inf{"le", "+Inf"};
  w.sample(id, "_bucket", {}, h.count(), &inf);
  w.sample(id, "_count", {}, h.count());
  w.sample(id, "_sum", {}, static_cast<double>(h.sum_ns()) * 1e-9);
}

std::string hex_id(std::uint32_t can_id) {
  std::array<char, 16> buf{'0', 'x'};
  const auto r = std::to_chars(buf.data() + 2, buf.data() + buf.size(), can_id, 16);
  return std::string(buf.data(), r.ptr);
}

}  // namespace

std::string_view to_string(MetricType type) {
  switch (type) {
    case MetricType::counter: return "counter";
    case MetricType::gauge: return "gauge";
    case MetricType::histogram: return "histogram";
    case MetricType::info: return "info";
  }
  return "unknown";
}

std::span<const MetricFamily> metric_families() { return kFamilies; }

void render(const Pipeline& p, const BuildInfo& build, const EndpointCounters& endpoint, TextFormat format,
            std::string& out) {
  out.clear();
  PageWriter w(format, out);
  const fdi::HealthStatus& h = p.health();
  const bool known = p.has_health();
  const int n = p.config().node_count;

  w.family(Family::build);
  w.sample(Family::build, "_info", {{"version", build.version}, {"detector", fdi::to_string(p.config().fdi.detector)}},
           std::uint64_t{1});
  w.family(Family::epochs);
  w.sample(Family::epochs, "_total", {}, p.epochs());
  w.family(Family::health_changes);
  w.sample(Family::health_changes, "_total", {}, p.health_changes());
  w.family(Family::isolations);
  w.sample(Family::isolations, "_total", {}, h.isolations_total);
  w.family(Family::fdi_capability);
  // Before the first epoch nothing is known: no capability, as HEALTH says.
  const fdi::FdiCapability capability = known ? h.capability : fdi::FdiCapability::settling;
  for (const fdi::FdiCapability c : kCapabilities) {
    w.sample(Family::fdi_capability, "", {{"capability", fdi::to_string(c)}}, c == capability);
  }
  w.family(Family::fault_not_isolable);
  w.sample(Family::fault_not_isolable, "", {}, known && h.fault_present_not_isolable);

  // Per sensor; the labels are the 1-based sensor number and its node's CAN identifier.
  std::array<std::string, fdi::kMaxSensors> sensor_ids;
  std::array<std::string, fdi::kMaxSensors> node_ids;
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    sensor_ids[i] = std::to_string(k + 1);
    node_ids[i] = hex_id(p.config().nodes[i].can_id);
  }
  const auto per_sensor = [&](Family id, auto&& value_of) {
    w.family(id);
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      value_of(i, Label{"sensor", sensor_ids[i]}, Label{"node", node_ids[i]});
    }
  };
  per_sensor(Family::sensor_state, [&](std::size_t i, Label s, Label nd) {
    const fdi::SensorState state = known ? h.sensors[i].state : fdi::SensorState::settling;
    for (const fdi::SensorState st : kStates) {
      w.sample(Family::sensor_state, "", {s, nd, {"state", fdi::to_string(st)}}, st == state);
    }
  });
  per_sensor(Family::sensor_confidence, [&](std::size_t i, Label s, Label nd) {
    w.sample(Family::sensor_confidence, "", {s, nd}, known ? h.sensors[i].confidence : 0.0);
  });
  per_sensor(Family::sensor_fault_estimate, [&](std::size_t i, Label s, Label nd) {
    w.sample(Family::sensor_fault_estimate, "", {s, nd}, h.sensors[i].fault_estimate_mps2);
  });
  per_sensor(Family::sensor_bias_estimate, [&](std::size_t i, Label s, Label nd) {
    w.sample(Family::sensor_bias_estimate, "", {s, nd}, h.sensors[i].bias_estimate_mps2);
  });
  per_sensor(Family::sensor_in_use, [&](std::size_t i, Label s, Label nd) {
    w.sample(Family::sensor_in_use, "", {s, nd}, known && h.sensors[i].in_use);
  });
  per_sensor(Family::sensor_isolations, [&](std::size_t i, Label s, Label nd) {
    w.sample(Family::sensor_isolations, "_total", {s, nd}, h.sensors[i].isolations);
  });
  per_sensor(Family::sensor_epochs, [&](std::size_t i, Label s, Label nd) {
    const fdi::SensorHealth& sh = h.sensors[i];
    w.sample(Family::sensor_epochs, "_total", {s, nd, {"kind", "in_use"}}, sh.epochs_in_use);
    w.sample(Family::sensor_epochs, "_total", {s, nd, {"kind", "suspect"}}, sh.epochs_suspect);
    w.sample(Family::sensor_epochs, "_total", {s, nd, {"kind", "missing"}}, sh.epochs_missing);
    w.sample(Family::sensor_epochs, "_total", {s, nd, {"kind", "stale"}}, sh.epochs_stale);
    w.sample(Family::sensor_epochs, "_total", {s, nd, {"kind", "invalid"}}, sh.epochs_invalid);
  });
  per_sensor(Family::sensor_lost_samples, [&](std::size_t i, Label s, Label nd) {
    w.sample(Family::sensor_lost_samples, "_total", {s, nd}, p.aligner().node_stats(static_cast<int>(i) + 1).lost);
  });

  // Per source. The source's own counters exist only when a FrameSource is attached.
  const std::vector<SourceView>& sources = p.sources();
  const auto per_source = [&](Family id, bool needs_source, auto&& value_of) {
    w.family(id);
    for (std::size_t i = 0; i < sources.size(); ++i) {
      if (needs_source && sources[i].source == nullptr) continue;
      value_of(i, Label{"source", sources[i].name});
    }
  };
  per_source(Family::source_up, false, [&](std::size_t i, Label src) {
    w.sample(Family::source_up, "", {src},
             sources[i].source == nullptr || sources[i].status.state == drivers::SourceState::up);
  });
  per_source(Family::bus_state, false, [&](std::size_t i, Label src) {
    const BusLevel level = p.bus_level(i);
    for (const BusLevel l : kBusLevels) w.sample(Family::bus_state, "", {src, {"state", to_string(l)}}, l == level);
  });
  per_source(Family::bus_error_frames, false, [&](std::size_t i, Label src) {
    w.sample(Family::bus_error_frames, "_total", {src}, p.router().traffic().at(i).bus.error_frames);
  });
  per_source(Family::frames, true, [&](std::size_t i, Label src) {
    w.sample(Family::frames, "_total", {src}, sources[i].source->counters().frames);
  });
  per_source(Family::samples, false, [&](std::size_t i, Label src) {
    w.sample(Family::samples, "_total", {src}, p.router().traffic().at(i).frames.samples);
  });
  per_source(Family::frames_ignored, false, [&](std::size_t i, Label src) {
    const drivers::FrameCounts& f = p.router().traffic().at(i).frames;
    const std::array<std::pair<std::string_view, std::uint64_t>, 6> reasons{{{"unknown_id", f.unknown_id},
                                                                             {"wrong_length", f.wrong_length},
                                                                             {"error_frame", f.error_frames},
                                                                             {"fd", f.fd_frames},
                                                                             {"remote", f.remote_frames},
                                                                             {"extended", f.extended_frames}}};
    for (const auto& [reason, count] : reasons) {
      w.sample(Family::frames_ignored, "_total", {src, {"reason", reason}}, count);
    }
  });
  per_source(Family::kernel_drops, true, [&](std::size_t i, Label src) {
    w.sample(Family::kernel_drops, "_total", {src}, sources[i].source->counters().kernel_drops);
  });
  per_source(Family::malformed, true, [&](std::size_t i, Label src) {
    w.sample(Family::malformed, "_total", {src}, sources[i].source->counters().malformed);
  });

  histogram(w, Family::epoch_latency, p.push_latency());
  histogram(w, Family::alignment_wait, p.alignment_wait());

  w.family(Family::scrapes);
  w.sample(Family::scrapes, "_total", {}, endpoint.scrapes);
  w.family(Family::refused_connections);
  w.sample(Family::refused_connections, "_total", {}, endpoint.refused_over_limit);
  w.family(Family::rejected_requests);
  w.sample(Family::rejected_requests, "_total", {}, endpoint.rejected_requests);
  w.end();
}

}  // namespace rimu::daemon::metrics
