#include "daemon/config/config_render.hpp"

#include <sstream>

#include <toml++/toml.h>

#include "daemon/protocol/health_protocol.hpp"

namespace rimu::daemon {
namespace {

std::string octal(unsigned mode) {
  std::ostringstream s;
  s << '0' << std::oct << mode;
  return s.str();
}

toml::array axis_array(const std::array<double, 3>& axis) {
  toml::array a;
  for (double x : axis) a.push_back(x);
  return a;
}

toml::array string_array(const std::vector<std::string>& values) {
  toml::array a;
  for (const std::string& v : values) a.push_back(v);
  return a;
}

toml::value<std::int64_t> hex(std::uint32_t id) {
  toml::value<std::int64_t> v(static_cast<std::int64_t>(id));
  v.flags(toml::value_flags::format_as_hexadecimal);
  return v;
}

}  // namespace

std::string effective_config_toml(const DaemonConfig& c) {
  toml::table root;
  root.insert("imu", toml::table{{"node_count", c.node_count}, {"sample_rate_hz", c.sample_rate_hz}});
  root.insert("alignment", toml::table{{"epoch_rate_hz", c.epoch_rate_hz},
                                       {"latency_budget_us", c.latency_budget_us},
                                       {"stale_after_periods", c.stale_after_periods}});
  toml::table can;
  can.insert("base_id", hex(c.can_base_id));
  root.insert("can", std::move(can));
  root.insert("geometry", toml::table{{"cone_half_angle_deg", c.cone_half_angle_deg}});
  root.insert("noise", toml::table{{"sigma_mps2", c.sigma_mps2}});
  const fdi::HealthEngineSettings& f = c.fdi;
  root.insert("fdi", toml::table{{"detector", std::string(fdi::to_string(f.detector))},
                                 {"false_alarm_probability", f.epsa.false_alarm_probability},
                                 {"dsd_threshold_sigma", f.epsa.dsd_threshold_sigma},
                                 {"persistence_k", f.persistence_k},
                                 {"persistence_n", f.persistence_n},
                                 {"flat_line_epochs", f.flat_line_epochs},
                                 {"estimate_noise_online", f.estimate_noise_online},
                                 {"bias_time_constant_epochs", f.bias_time_constant_epochs},
                                 {"bias_limit_mps2", f.bias_limit_mps2},
                                 {"sequential",
                                  toml::table{{"false_detection_per_epoch", f.sequential.false_detection_per_epoch},
                                              {"consistency_probability", f.sequential.consistency_probability},
                                              {"decision_margin", f.sequential.decision_margin},
                                              {"pair_penalty", f.sequential.pair_penalty}}}});
  toml::array sources;
  for (const SourceConfig& s : c.sources) {
    toml::table t{{"name", s.name}, {"kind", std::string(to_string(s.kind))}};
    if (s.kind == SourceKind::socketcan) {
      t.insert("interface", s.interface);
    } else if (s.kind == SourceKind::virtual_stream) {
      t.insert("path", s.path);
    } else {
      t.insert("port", s.port);
      t.insert("baud", s.baud);
      t.insert("bitrate", static_cast<std::int64_t>(s.bitrate_bps));
    }
    toml::array nodes;
    for (int k : s.nodes) nodes.push_back(k);
    t.insert("nodes", std::move(nodes));
    sources.push_back(std::move(t));
  }
  root.insert("source", std::move(sources));
  toml::array nodes;
  for (const NodeConfig& n : c.nodes) {
    toml::table t{{"id", n.id}, {"axis", axis_array(n.axis)}, {"sigma_mps2", n.sigma_mps2}};
    t.insert("can_id", hex(n.can_id));
    nodes.push_back(std::move(t));
  }
  root.insert("node", std::move(nodes));
  toml::table socket{{"enabled", c.socket.enabled},
                     {"path", c.socket.path},
                     {"mode", octal(c.socket.mode)},
                     {"group", c.socket.group},
                     {"tcp_port", static_cast<std::int64_t>(c.socket.tcp_port)},
                     {"admin_groups", string_array(c.socket.admin_groups)},
                     {"max_clients", static_cast<std::int64_t>(c.socket.max_clients)},
                     {"max_clients_per_user", static_cast<std::int64_t>(c.socket.max_clients_per_user)},
                     {"admin_reserve", static_cast<std::int64_t>(c.socket.admin_reserve)},
                     {"idle_timeout_s", c.socket.idle_timeout_s}};
  root.insert("socket", std::move(socket));
  const RecorderConfig& r = c.recorder;
  root.insert("recorder", toml::table{{"enabled", r.enabled},
                                      {"frames_path", r.frames_path},
                                      {"frames_max_bytes", static_cast<std::int64_t>(r.frames_max_bytes)},
                                      {"frames_keep", r.frames_keep},
                                      {"journal_path", r.journal_path},
                                      {"flush_interval_ms", r.flush_interval_ms}});
  root.insert("metrics", toml::table{{"listen", c.metrics.listen}});
  root.insert("daemon", toml::table{{"user", c.user}});

  std::ostringstream out;
  out << "# rimud effective configuration (from " << c.origin << ")\n\n";
  out << toml::toml_formatter(root,
                              toml::toml_formatter::default_flags | toml::format_flags::allow_hexadecimal_integers)
      << '\n';
  return out.str();
}

nlohmann::json config_object(const DaemonConfig& c) {
  using nlohmann::json;
  const fdi::HealthEngineSettings& f = c.fdi;
  json sources = json::array();
  for (const SourceConfig& s : c.sources) {
    json j{{"name", s.name}, {"kind", to_string(s.kind)}, {"nodes", s.nodes}};
    if (s.kind == SourceKind::socketcan) {
      j["interface"] = s.interface;
    } else if (s.kind == SourceKind::virtual_stream) {
      j["path"] = s.path;
    } else {
      j["port"] = s.port;
      j["baud"] = s.baud;
      j["bitrate"] = s.bitrate_bps;
    }
    sources.push_back(std::move(j));
  }
  json nodes = json::array();
  for (const NodeConfig& n : c.nodes) {
    nodes.push_back(json{{"id", n.id},
                         {"can_id", n.can_id},
                         {"axis", n.axis},
                         {"axis_from", n.axis_configured ? "configured" : "cone"},
                         {"sigma_mps2", n.sigma_mps2},
                         {"source", n.source}});
  }
  return json{
      {protocol::kClassKey, protocol::kClassConfig},
      {"origin", c.origin},
      {"imu", {{"node_count", c.node_count}, {"sample_rate_hz", c.sample_rate_hz}}},
      {"alignment",
       {{"epoch_rate_hz", c.epoch_rate_hz},
        {"latency_budget_us", c.latency_budget_us},
        {"stale_after_periods", c.stale_after_periods}}},
      {"can", {{"base_id", c.can_base_id}}},
      {"geometry", {{"cone_half_angle_deg", c.cone_half_angle_deg}}},
      {"noise", {{"sigma_mps2", c.sigma_mps2}}},
      {"fdi",
       {{"detector", fdi::to_string(f.detector)},
        {"false_alarm_probability", f.epsa.false_alarm_probability},
        {"dsd_threshold_sigma", f.epsa.dsd_threshold_sigma},
        {"persistence_k", f.persistence_k},
        {"persistence_n", f.persistence_n},
        {"flat_line_epochs", f.flat_line_epochs},
        {"estimate_noise_online", f.estimate_noise_online},
        {"bias_time_constant_epochs", f.bias_time_constant_epochs},
        {"bias_limit_mps2", f.bias_limit_mps2},
        {"sequential",
         {{"false_detection_per_epoch", f.sequential.false_detection_per_epoch},
          {"consistency_probability", f.sequential.consistency_probability},
          {"decision_margin", f.sequential.decision_margin},
          {"pair_penalty", f.sequential.pair_penalty}}}}},
      {"source", std::move(sources)},
      {"node", std::move(nodes)},
      {"socket",
       {{"enabled", c.socket.enabled},
        {"path", c.socket.path},
        {"mode", octal(c.socket.mode)},
        {"group", c.socket.group},
        {"tcp_port", c.socket.tcp_port},
        {"admin_groups", c.socket.admin_groups},
        {"max_clients", c.socket.max_clients},
        {"max_clients_per_user", c.socket.max_clients_per_user},
        {"admin_reserve", c.socket.admin_reserve},
        {"idle_timeout_s", c.socket.idle_timeout_s}}},
      {"recorder",
       {{"enabled", c.recorder.enabled},
        {"frames_path", c.recorder.frames_path},
        {"frames_max_bytes", c.recorder.frames_max_bytes},
        {"frames_keep", c.recorder.frames_keep},
        {"journal_path", c.recorder.journal_path},
        {"flush_interval_ms", c.recorder.flush_interval_ms}}},
      {"metrics", {{"listen", c.metrics.listen}}},
      {"daemon", {{"user", c.user}}},
  };
}

}  // namespace rimu::daemon
