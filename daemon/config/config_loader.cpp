#include "daemon/config/config_loader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include <toml++/toml.h>

#include "daemon/config/layer_checks.hpp"
#include "drivers/transport/slcan_encoder.hpp"
#include "fdi/configuration_error.hpp"

namespace rimu::daemon {
namespace {

constexpr std::size_t kMaxProblems = 50;  // past this, a file is hopeless; stop listing
constexpr std::size_t kMaxUnixPathBytes = 107;  // sun_path holds 108 with the terminating NUL
constexpr std::size_t kMaxInterfaceName = 15;   // IFNAMSIZ - 1
constexpr std::size_t kMaxSourceName = 64;

const char* type_name(toml::node_type t) {
  switch (t) {
    case toml::node_type::none: return "nothing";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
  }
  return "something";
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(std::numeric_limits<double>::max_digits10);
  s << v;
  return s.str();
}

// The line of `key` in `t`, or of the table itself when the key is absent.
std::uint32_t line_of(const toml::table& t, std::string_view key) {
  const toml::node* n = t.get(key);
  return (n != nullptr ? n->source() : t.source()).begin.line;
}

// The line of a dotted key ("fdi.sequential.decision_margin"), or of the deepest table of it
// that the file has; 0 when the file has none of it (a default).
std::uint32_t line_of_key(const toml::table& root, std::string_view dotted) {
  const toml::table* t = &root;
  std::uint32_t line = 0;
  while (t != nullptr && !dotted.empty()) {
    const std::size_t dot = dotted.find('.');
    const toml::node* n = t->get(dotted.substr(0, dot));
    if (n == nullptr) break;
    line = n->source().begin.line;
    if (dot == std::string_view::npos) break;
    dotted.remove_prefix(dot + 1);
    t = n->as_table();
  }
  return line;
}

std::string key_path(std::string_view prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  std::string path(prefix);
  path += '.';
  path += key;
  return path;
}

std::string indexed(std::string_view array, std::size_t i) {
  return std::string(array) + '[' + std::to_string(i) + ']';
}

bool is_simple_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxSourceName) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.' || c == ':' || c == '/';
  });
}

// Reads one file's worth of tables, collecting problems rather than stopping at the first.
class Loader {
 public:
  explicit Loader(std::string file) : file_(std::move(file)) {}

  void problem(std::uint32_t line, std::string key, std::string message) {
    if (problems_.size() < kMaxProblems) {
      problems_.push_back(ConfigProblem{file_, line, std::move(key), std::move(message)});
    }
  }
  void problem(const toml::node& at, std::string key, std::string message) {
    problem(at.source().begin.line, std::move(key), std::move(message));
  }
  bool failed() const { return !problems_.empty(); }
  std::vector<ConfigProblem> take_problems() { return std::move(problems_); }
  const std::string& file() const { return file_; }

  // Unknown keys are errors: a misspelt key silently falling back to its default is the
  // configuration bug that is hardest to see.
  void allow_only(const toml::table& table, std::string_view prefix,
                  std::initializer_list<std::string_view> known) {
    for (auto&& [key, node] : table) {
      if (std::find(known.begin(), known.end(), key.str()) == known.end()) {
        const std::uint32_t line = key.source().begin.line != 0 ? key.source().begin.line
                                                                 : node.source().begin.line;
        std::string allowed;
        for (std::string_view k : known) {
          if (!allowed.empty()) allowed += ", ";
          allowed += k;
        }
        problem(line, key_path(prefix, key.str()), "unknown key (known here: " + allowed + ")");
      }
    }
  }

  const toml::table* table(const toml::table& parent, std::string_view prefix, std::string_view key) {
    const toml::node* node = parent.get(key);
    if (node == nullptr) return nullptr;
    if (!node->is_table()) {
      problem(*node, key_path(prefix, key), std::string("expected a table, got ") + type_name(node->type()));
      return nullptr;
    }
    return node->as_table();
  }

  const toml::array* table_array(const toml::table& parent, std::string_view key) {
    const toml::node* node = parent.get(key);
    if (node == nullptr) return nullptr;
    if (!node->is_array_of_tables()) {
      problem(*node, std::string(key),
              std::string("expected an array of tables ([[") + std::string(key) + "]]), got " +
                  type_name(node->type()));
      return nullptr;
    }
    return node->as_array();
  }

  // A number in [lo, hi] (integers are accepted where a real number is expected).
  void number(const toml::table& t, std::string_view prefix, std::string_view key, double& out,
              double lo, double hi, bool lo_exclusive = false) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return;
    const std::string path = key_path(prefix, key);
    double v = 0.0;
    if (const auto* f = node->as_floating_point()) {
      v = f->get();
    } else if (const auto* i = node->as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      problem(*node, path, std::string("expected a number, got ") + type_name(node->type()));
      return;
    }
    const bool below = lo_exclusive ? !(v > lo) : !(v >= lo);
    if (!std::isfinite(v) || below || v > hi) {
      problem(*node, path,
              format_number(v) + " is out of range " + (lo_exclusive ? "(" : "[") + format_number(lo) +
                  ", " + format_number(hi) + "]");
      return;
    }
    out = v;
  }

  template <class Int>
  void integer(const toml::table& t, std::string_view prefix, std::string_view key, Int& out,
               std::int64_t lo, std::int64_t hi) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return;
    std::int64_t v = 0;
    if (!read_integer(*node, key_path(prefix, key), lo, hi, v)) return;
    out = static_cast<Int>(v);
  }

  bool read_integer(const toml::node& node, const std::string& path, std::int64_t lo, std::int64_t hi,
                    std::int64_t& out) {
    const auto* i = node.as_integer();
    if (i == nullptr) {
      problem(node, path, std::string("expected an integer, got ") + type_name(node.type()));
      return false;
    }
    const std::int64_t v = i->get();
    if (v < lo || v > hi) {
      problem(node, path,
              std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return false;
    }
    out = v;
    return true;
  }

  void boolean(const toml::table& t, std::string_view prefix, std::string_view key, bool& out) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return;
    if (const auto* b = node->as_boolean()) {
      out = b->get();
    } else {
      problem(*node, key_path(prefix, key), std::string("expected a boolean, got ") + type_name(node->type()));
    }
  }

  bool string(const toml::table& t, std::string_view prefix, std::string_view key, std::string& out) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return false;
    if (const auto* s = node->as_string()) {
      out = s->get();
      return true;
    }
    problem(*node, key_path(prefix, key), std::string("expected a string, got ") + type_name(node->type()));
    return false;
  }

  void string_list(const toml::table& t, std::string_view prefix, std::string_view key,
                   std::vector<std::string>& out) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return;
    const std::string path = key_path(prefix, key);
    const auto* a = node->as_array();
    if (a == nullptr) {
      problem(*node, path, std::string("expected an array of strings, got ") + type_name(node->type()));
      return;
    }
    std::vector<std::string> values;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      if (const auto* s = e.as_string()) {
        values.push_back(s->get());
      } else {
        problem(e, indexed(path, i), std::string("expected a string, got ") + type_name(e.type()));
        return;
      }
    }
    out = std::move(values);
  }

 private:
  std::string file_;
  std::vector<ConfigProblem> problems_;
};

struct NodeEntry {
  std::string prefix;  // "node[2]"
  std::uint32_t line = 0;
  std::optional<std::uint32_t> can_id;
  std::uint32_t can_id_line = 0;
  std::optional<std::array<double, 3>> axis;
  std::uint32_t axis_line = 0;
  std::optional<double> sigma_mps2;
};

struct SourceEntry {
  std::uint32_t line = 0;
  std::uint32_t nodes_line = 0;
  bool has_nodes = false;
  SourceConfig config;
};

void read_imu(Loader& l, const toml::table& root, DaemonConfig& c) {
  const toml::table* t = l.table(root, "", "imu");
  if (t == nullptr) return;
  l.allow_only(*t, "imu", {"node_count", "sample_rate_hz"});
  l.integer(*t, "imu", "node_count", c.node_count, fdi::kMinSensors, fdi::kMaxSensors);
  l.number(*t, "imu", "sample_rate_hz", c.sample_rate_hz, 1.0, drivers::alignment::kMaxSampleRate_hz);
}

void read_alignment(Loader& l, const toml::table& root, DaemonConfig& c) {
  c.epoch_rate_hz = c.sample_rate_hz;
  const toml::table* t = l.table(root, "", "alignment");
  if (t == nullptr) return;
  l.allow_only(*t, "alignment", {"epoch_rate_hz", "latency_budget_us", "stale_after_periods"});
  l.number(*t, "alignment", "epoch_rate_hz", c.epoch_rate_hz, 1.0, drivers::alignment::kMaxSampleRate_hz);
  l.integer(*t, "alignment", "latency_budget_us", c.latency_budget_us, 0, 1'000'000);
  l.integer(*t, "alignment", "stale_after_periods", c.stale_after_periods, 1, 10'000);
  // The aligner keeps kSampleHistoryCapacity samples per node; the budget has to fit in half.
  const double budget_samples = static_cast<double>(c.latency_budget_us) * 1e-6 * c.sample_rate_hz;
  const double max_samples = static_cast<double>(drivers::alignment::kSampleHistoryCapacity) / 2.0;
  if (budget_samples > max_samples) {
    l.problem(line_of(*t, "latency_budget_us"), "alignment.latency_budget_us",
              std::to_string(c.latency_budget_us) + " us spans " + format_number(budget_samples) +
                  " samples at " + format_number(c.sample_rate_hz) + " Hz; at most " +
                  format_number(max_samples) + " fit the aligner's history");
  }
}

void read_fdi(Loader& l, const toml::table& root, DaemonConfig& c) {
  const toml::table* t = l.table(root, "", "fdi");
  if (t == nullptr) return;
  l.allow_only(*t, "fdi",
               {"detector", "method", "false_alarm_probability", "dsd_threshold_sigma", "persistence_k",
                "persistence_n", "flat_line_epochs", "estimate_noise_online", "bias_time_constant_epochs",
                "bias_limit_mps2", "sequential"});
  fdi::HealthEngineSettings& s = c.fdi;
  std::string name;
  if (l.string(*t, "fdi", "detector", name)) {
    if (!fdi::parse_detector_kind(name, s.detector)) {
      l.problem(*t->get("detector"), "fdi.detector",
                "'" + name + "' is not a detector (sequential, epsa, modified-epsa)");
    }
  }
  if (l.string(*t, "fdi", "method", name)) {
    if (!fdi::parse_method(name, s.epsa.method)) {
      l.problem(*t->get("method"), "fdi.method", "'" + name + "' is not a method (psa, epsa, modified-epsa)");
    }
  }
  l.number(*t, "fdi", "false_alarm_probability", s.epsa.false_alarm_probability, 0.0, 0.5, true);
  l.number(*t, "fdi", "dsd_threshold_sigma", s.epsa.dsd_threshold_sigma, 0.0, 1000.0);
  l.integer(*t, "fdi", "persistence_k", s.persistence_k, 1, 64);
  l.integer(*t, "fdi", "persistence_n", s.persistence_n, 1, 64);
  l.integer(*t, "fdi", "flat_line_epochs", s.flat_line_epochs, 0, 1'000'000);
  l.boolean(*t, "fdi", "estimate_noise_online", s.estimate_noise_online);
  l.integer(*t, "fdi", "bias_time_constant_epochs", s.bias_time_constant_epochs, 0, 100'000'000);
  l.number(*t, "fdi", "bias_limit_mps2", s.bias_limit_mps2, 0.0, 1000.0, true);
  if (const toml::table* q = l.table(*t, "fdi", "sequential")) {
    l.allow_only(*q, "fdi.sequential",
                 {"false_detection_per_epoch", "consistency_probability", "decision_margin", "pair_penalty"});
    fdi::SequentialSettings& seq = s.sequential;
    l.number(*q, "fdi.sequential", "false_detection_per_epoch", seq.false_detection_per_epoch, 0.0, 0.5, true);
    l.number(*q, "fdi.sequential", "consistency_probability", seq.consistency_probability, 0.0, 0.5, true);
    l.number(*q, "fdi.sequential", "decision_margin", seq.decision_margin, 0.0, 1000.0);
    l.number(*q, "fdi.sequential", "pair_penalty", seq.pair_penalty, 0.0, 1000.0);
  }
  if (s.persistence_k > s.persistence_n) {
    l.problem(line_of(*t, "persistence_k"), "fdi.persistence_k",
              std::to_string(s.persistence_k) + " is above fdi.persistence_n = " + std::to_string(s.persistence_n) +
                  " (k of the last n epochs)");
  }
}

void read_nodes(Loader& l, const toml::table& root, const DaemonConfig& c, std::map<int, NodeEntry>& entries) {
  const toml::array* nodes = l.table_array(root, "node");
  if (nodes == nullptr) return;
  for (std::size_t i = 0; i < nodes->size(); ++i) {
    const toml::table& t = *nodes->get(i)->as_table();
    const std::string prefix = indexed("node", i);
    l.allow_only(t, prefix, {"id", "can_id", "axis", "sigma_mps2"});
    const toml::node* id_node = t.get("id");
    if (id_node == nullptr) {
      l.problem(t, prefix + ".id", "missing: every [[node]] needs its node number");
      continue;
    }
    std::int64_t id = 0;
    if (!l.read_integer(*id_node, prefix + ".id", 1, c.node_count, id)) continue;
    const int k = static_cast<int>(id);
    if (const auto it = entries.find(k); it != entries.end()) {
      l.problem(*id_node, prefix + ".id",
                "duplicate node " + std::to_string(k) + " (already configured at line " +
                    std::to_string(it->second.line) + ")");
      continue;
    }
    NodeEntry e;
    e.prefix = prefix;
    e.line = t.source().begin.line;
    if (const toml::node* n = t.get("can_id")) {
      std::int64_t v = 0;
      if (l.read_integer(*n, prefix + ".can_id", 0, drivers::NodeIdMap::kMaxStandardId, v)) {
        e.can_id = static_cast<std::uint32_t>(v);
        e.can_id_line = n->source().begin.line;
      }
    }
    if (const toml::node* n = t.get("axis")) {
      const auto* a = n->as_array();
      if (a == nullptr || a->size() != 3 ||
          !std::all_of(a->begin(), a->end(), [](const toml::node& x) { return x.is_number(); })) {
        l.problem(*n, prefix + ".axis", "expected an array of three numbers [x, y, z]");
      } else {
        std::array<double, 3> axis{};
        for (std::size_t j = 0; j < 3; ++j) axis[j] = a->get(j)->value<double>().value_or(0.0);
        const double norm = std::hypot(axis[0], axis[1], axis[2]);
        if (!std::isfinite(norm) || norm < 1e-9) {
          l.problem(*n, prefix + ".axis", "is not a usable direction (zero or non-finite)");
        } else {
          // Printed effective configurations hold unit axes already; dividing again would
          // move them by an ulp and make the printed file run differently from the original.
          if (std::abs(norm - 1.0) > 1e-12) {
            for (double& x : axis) x /= norm;
          }
          e.axis = axis;
          e.axis_line = n->source().begin.line;
        }
      }
    }
    double sigma = 0.0;
    if (t.get("sigma_mps2") != nullptr) {
      l.number(t, prefix, "sigma_mps2", sigma, 0.0, 1000.0, true);
      if (sigma > 0.0) e.sigma_mps2 = sigma;
    }
    entries.emplace(k, e);
  }
}

void read_sources(Loader& l, const toml::table& root, const DaemonConfig& c, std::vector<SourceEntry>& out) {
  const toml::array* sources = l.table_array(root, "source");
  if (sources == nullptr) return;
  for (std::size_t i = 0; i < sources->size(); ++i) {
    const toml::table& t = *sources->get(i)->as_table();
    const std::string prefix = indexed("source", i);
    l.allow_only(t, prefix, {"name", "kind", "interface", "port", "baud", "bitrate", "path", "nodes"});
    SourceEntry e;
    e.line = t.source().begin.line;
    SourceConfig& s = e.config;
    std::string kind = "socketcan";
    if (l.string(t, prefix, "kind", kind)) {
      if (kind == "socketcan") {
        s.kind = SourceKind::socketcan;
      } else if (kind == "slcan") {
        s.kind = SourceKind::slcan;
      } else if (kind == "virtual") {
        s.kind = SourceKind::virtual_stream;
      } else {
        l.problem(*t.get("kind"), prefix + ".kind",
                  "'" + kind + "' is not a source kind (socketcan, slcan, virtual)");
        continue;
      }
    }
    const bool has_interface = l.string(t, prefix, "interface", s.interface);
    const bool has_port = l.string(t, prefix, "port", s.port);
    const bool has_name = l.string(t, prefix, "name", s.name);
    const bool has_path = l.string(t, prefix, "path", s.path);
    if (has_path && s.kind != SourceKind::virtual_stream) {
      l.problem(*t.get("path"), prefix + ".path", "is for kind = \"virtual\" sources");
    }
    if (s.kind == SourceKind::virtual_stream) {
      for (const char* key : {"interface", "port", "baud", "bitrate"}) {
        if (t.get(key) != nullptr) {
          l.problem(*t.get(key), prefix + "." + key, "is not for kind = \"virtual\" sources");
        }
      }
      if (!has_path || s.path.empty()) {
        l.problem(line_of(t, "path"), prefix + ".path",
                  "missing: a virtual source needs the FIFO it reads records from");
        continue;
      }
      if (!has_name) {
        const std::size_t slash = s.path.find_last_of('/');
        s.name = slash == std::string::npos ? s.path : s.path.substr(slash + 1);
      }
    } else if (s.kind == SourceKind::socketcan) {
      if (has_port) l.problem(*t.get("port"), prefix + ".port", "is for kind = \"slcan\" sources");
      if (t.get("baud") != nullptr) l.problem(*t.get("baud"), prefix + ".baud", "is for kind = \"slcan\" sources");
      if (t.get("bitrate") != nullptr) {
        l.problem(*t.get("bitrate"), prefix + ".bitrate",
                  "is for kind = \"slcan\" sources (a SocketCAN interface's bit rate is set with ip link)");
      }
      if (!has_interface && has_name) s.interface = s.name;
      if (s.interface.empty()) {
        l.problem(line_of(t, "interface"), prefix + ".interface",
                  "missing: a socketcan source needs its interface (\"can0\")");
        continue;
      }
      if (s.interface.size() > kMaxInterfaceName ||
          !std::all_of(s.interface.begin(), s.interface.end(),
                       [](char ch) { return ch > ' ' && ch != '/' && ch != ':' && ch < 127; })) {
        l.problem(line_of(t, has_interface ? "interface" : "name"), prefix + ".interface",
                  "'" + s.interface + "' is not a network interface name (1 to 15 characters, no '/', ':' or spaces)");
        continue;
      }
      if (!has_name) s.name = s.interface;
    } else {
      if (has_interface) {
        l.problem(*t.get("interface"), prefix + ".interface", "is for kind = \"socketcan\" sources");
      }
      if (!has_port || s.port.empty()) {
        l.problem(line_of(t, "port"), prefix + ".port",
                  "missing: an slcan source needs its serial port (\"/dev/ttyUSB0\")");
        continue;
      }
      l.integer(t, prefix, "baud", s.baud, 300, 12'000'000);
      std::int64_t bitrate = s.bitrate_bps;
      l.integer(t, prefix, "bitrate", bitrate, 1, 1'000'000);
      if (!drivers::slcan_bitrate_from_bps(static_cast<std::uint32_t>(bitrate))) {
        l.problem(line_of(t, "bitrate"), prefix + ".bitrate",
                  std::to_string(bitrate) +
                      " bit/s has no slcan code (10000, 20000, 50000, 100000, 125000, 250000, 500000, "
                      "800000, 1000000)");
      }
      s.bitrate_bps = static_cast<std::uint32_t>(bitrate);
      if (!has_name) {
        const std::size_t slash = s.port.find_last_of('/');
        s.name = slash == std::string::npos ? s.port : s.port.substr(slash + 1);
      }
    }
    if (!is_simple_name(s.name)) {
      l.problem(line_of(t, "name"), prefix + ".name",
                "'" + s.name + "' is not usable as a source name (1 to 64 of A-Z a-z 0-9 _ - . : /)");
      continue;
    }
    if (const toml::node* n = t.get("nodes")) {
      e.nodes_line = n->source().begin.line;
      const auto* a = n->as_array();
      if (a == nullptr) {
        l.problem(*n, prefix + ".nodes", std::string("expected an array of node numbers, got ") + type_name(n->type()));
        continue;
      }
      bool ok = true;
      for (std::size_t j = 0; j < a->size(); ++j) {
        std::int64_t k = 0;
        if (!l.read_integer(*a->get(j), indexed(prefix + ".nodes", j), 1, c.node_count, k)) {
          ok = false;
          continue;
        }
        if (std::find(s.nodes.begin(), s.nodes.end(), k) != s.nodes.end()) {
          l.problem(*a->get(j), indexed(prefix + ".nodes", j), "node " + std::to_string(k) + " is listed twice");
          ok = false;
          continue;
        }
        s.nodes.push_back(static_cast<int>(k));
      }
      if (!ok) continue;
      std::sort(s.nodes.begin(), s.nodes.end());
      e.has_nodes = true;
    }
    out.push_back(std::move(e));
  }
}

void read_socket(Loader& l, const toml::table& root, DaemonConfig& c) {
  const toml::table* t = l.table(root, "", "socket");
  if (t == nullptr) return;
  SocketConfig& s = c.socket;
  l.allow_only(*t, "socket", {"enabled", "path", "mode", "group", "tcp_port", "admin_groups", "max_clients"});
  l.boolean(*t, "socket", "enabled", s.enabled);
  if (l.string(*t, "socket", "path", s.path)) {
    if (s.path.empty() || s.path.size() > kMaxUnixPathBytes || s.path.find('\0') != std::string::npos) {
      l.problem(*t->get("path"), "socket.path",
                "'" + s.path + "' is not a usable Unix socket path (1 to " + std::to_string(kMaxUnixPathBytes) +
                    " bytes)");
    }
  }
  if (const toml::node* n = t->get("mode")) {
    // TOML has octal integers (0o660); a string "0660" is accepted too, as chmod spells it.
    std::int64_t mode = -1;
    if (const auto* i = n->as_integer()) {
      mode = i->get();
    } else if (const auto* str = n->as_string()) {
      const std::string& text = str->get();
      char* end = nullptr;
      const long parsed = std::strtol(text.c_str(), &end, 8);
      if (!text.empty() && end != nullptr && *end == '\0') mode = parsed;
    } else {
      l.problem(*n, "socket.mode", std::string("expected an octal integer (0o660) or string (\"0660\"), got ") +
                                       type_name(n->type()));
      mode = static_cast<std::int64_t>(s.mode);
    }
    if (mode < 0 || mode > 0777) {
      l.problem(*n, "socket.mode", "is not a permission mode (0 to 0o777)");
    } else {
      s.mode = static_cast<unsigned>(mode);
    }
  }
  l.string(*t, "socket", "group", s.group);
  l.integer(*t, "socket", "tcp_port", s.tcp_port, 0, 65535);
  l.string_list(*t, "socket", "admin_groups", s.admin_groups);
  l.integer(*t, "socket", "max_clients", s.max_clients, 1, 65536);
}

void read_recorder(Loader& l, const toml::table& root, DaemonConfig& c) {
  const toml::table* t = l.table(root, "", "recorder");
  if (t == nullptr) return;
  RecorderConfig& r = c.recorder;
  l.allow_only(*t, "recorder",
               {"enabled", "frames_path", "frames_max_bytes", "frames_keep", "journal_path", "flush_interval_ms"});
  l.boolean(*t, "recorder", "enabled", r.enabled);
  l.string(*t, "recorder", "frames_path", r.frames_path);
  l.integer(*t, "recorder", "frames_max_bytes", r.frames_max_bytes, 4096, std::int64_t{1} << 40);
  l.integer(*t, "recorder", "frames_keep", r.frames_keep, 1, 1000);
  l.string(*t, "recorder", "journal_path", r.journal_path);
  l.integer(*t, "recorder", "flush_interval_ms", r.flush_interval_ms, 1, kMaxFlushInterval_ms);
  if (r.enabled && r.frames_path.empty() && r.journal_path.empty()) {
    l.problem(*t, "recorder", "enabled, but frames_path and journal_path are both empty");
  }
}

void read_daemon(Loader& l, const toml::table& root, DaemonConfig& c) {
  const toml::table* t = l.table(root, "", "daemon");
  if (t == nullptr) return;
  l.allow_only(*t, "daemon", {"user"});
  l.string(*t, "daemon", "user", c.user);
}

// Nodes, CAN identifiers, axes, sigmas and sources put together; the cross-checks that need
// all of them.
void resolve(Loader& l, const toml::table& root, DaemonConfig& c, const std::map<int, NodeEntry>& entries,
             std::vector<SourceEntry>& sources, std::uint32_t base_line) {
  bool base_reported = false;
  const fdi::Geometry cone = fdi::Geometry::cone(c.node_count, c.cone_half_angle_deg);
  c.nodes.clear();
  std::map<std::uint32_t, int> node_by_can_id;
  for (int k = 1; k <= c.node_count; ++k) {
    NodeConfig n;
    n.id = k;
    n.sigma_mps2 = c.sigma_mps2;
    const Eigen::Vector3d a = cone.axis(k - 1);
    n.axis = {a.x(), a.y(), a.z()};
    std::uint32_t id_line = base_line;
    std::string id_key = "can.base_id";
    const auto it = entries.find(k);
    if (it != entries.end()) {
      const NodeEntry& e = it->second;
      if (e.sigma_mps2) n.sigma_mps2 = *e.sigma_mps2;
      if (e.axis) {
        n.axis = *e.axis;
        n.axis_configured = true;
      }
      if (e.can_id) {
        n.can_id = *e.can_id;
        id_line = e.can_id_line;
        id_key = e.prefix + ".can_id";
      }
    }
    if (it == entries.end() || !it->second.can_id) {
      if (c.can_base_id + static_cast<std::uint32_t>(k) > drivers::NodeIdMap::kMaxStandardId) {
        if (!base_reported) {
          l.problem(base_line, "can.base_id",
                    "base " + std::to_string(c.can_base_id) + " + node " + std::to_string(k) +
                        " is past the 11-bit range (0x7FF)");
          base_reported = true;
        }
        continue;
      }
      n.can_id = c.can_base_id + static_cast<std::uint32_t>(k);
    }
    if (const auto dup = node_by_can_id.find(n.can_id); dup != node_by_can_id.end()) {
      l.problem(id_line, id_key,
                "node " + std::to_string(k) + " and node " + std::to_string(dup->second) + " both use CAN id " +
                    std::to_string(n.can_id));
    } else {
      node_by_can_id.emplace(n.can_id, k);
    }
    c.nodes.push_back(n);
  }

  if (sources.empty()) {
    SourceEntry e;
    e.config.name = kDefaultSourceName;
    e.config.interface = kDefaultSourceName;
    sources.push_back(e);
  }
  for (std::size_t i = 0; i < sources.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const SourceConfig& a = sources[i].config;
      const SourceConfig& b = sources[j].config;
      const bool same_device =
          a.kind == b.kind && (a.kind == SourceKind::socketcan ? a.interface == b.interface
                               : a.kind == SourceKind::slcan   ? a.port == b.port
                                                               : a.path == b.path);
      if (a.name == b.name) {
        l.problem(sources[i].line, indexed("source", i) + ".name",
                  "source name '" + a.name + "' is used twice (also at line " + std::to_string(sources[j].line) + ")");
      } else if (same_device) {
        l.problem(sources[i].line, indexed("source", i),
                  "reads the same device as source[" + std::to_string(j) + "] (line " +
                      std::to_string(sources[j].line) + ")");
      }
    }
  }
  std::vector<int> carrier(static_cast<std::size_t>(c.node_count), -1);
  for (std::size_t i = 0; i < sources.size(); ++i) {
    SourceEntry& e = sources[i];
    if (!e.has_nodes) {
      if (sources.size() > 1) {
        l.problem(e.line, indexed("source", i) + ".nodes",
                  "missing: with more than one source, each must list the nodes it carries");
        continue;
      }
      e.config.nodes.clear();
      for (int k = 1; k <= c.node_count; ++k) e.config.nodes.push_back(k);
    }
    for (int k : e.config.nodes) {
      int& owner = carrier[static_cast<std::size_t>(k - 1)];
      if (owner >= 0) {
        l.problem(e.nodes_line, indexed("source", i) + ".nodes",
                  "node " + std::to_string(k) + " is already carried by source '" +
                      sources[static_cast<std::size_t>(owner)].config.name + "'");
      } else {
        owner = static_cast<int>(i);
      }
    }
  }
  if (!l.failed()) {
    std::string uncovered;
    for (int k = 1; k <= c.node_count; ++k) {
      const int owner = carrier[static_cast<std::size_t>(k - 1)];
      if (owner < 0) {
        uncovered += (uncovered.empty() ? "" : ", ") + std::to_string(k);
      } else {
        c.nodes[static_cast<std::size_t>(k - 1)].source = sources[static_cast<std::size_t>(owner)].config.name;
      }
    }
    if (!uncovered.empty()) {
      l.problem(sources.front().line, "source",
                std::string(uncovered.find(',') == std::string::npos ? "node " : "nodes ") + uncovered +
                    " carried by no source");
    }
  }
  c.sources.clear();
  for (SourceEntry& e : sources) c.sources.push_back(std::move(e.config));

  if (l.failed()) return;
  // The FDI layer's own checks (rank of the axes, sigmas): its messages name the sensor.
  try {
    (void)c.geometry();
  } catch (const fdi::ConfigurationError& e) {
    std::uint32_t line = 0;
    std::string key = "geometry";
    for (const auto& [k, entry] : entries) {
      if (entry.axis) {
        line = entry.axis_line;
        key = entry.prefix + ".axis";
        break;
      }
    }
    if (line == 0) line = line_of(root, "geometry");
    l.problem(line, key, e.what());
    return;
  }
  // What the Pipeline's layers would refuse at startup, here with the key and its line.
  for (const LayerProblem& p : check_layers(c)) {
    if (!p.key.empty()) {
      l.problem(line_of_key(root, p.key), p.key, p.message);
      continue;
    }
    std::string key = "geometry";
    std::uint32_t line = 0;
    for (int k : p.nodes) {
      const auto it = entries.find(k);
      if (it != entries.end() && it->second.axis) {
        key = it->second.prefix + ".axis";
        line = it->second.axis_line;
        break;
      }
    }
    if (line == 0) {
      // Cone axes only: the cone's settings made them.
      key = root.get("geometry") != nullptr ? "geometry.cone_half_angle_deg" : "imu.node_count";
      line = line_of_key(root, key);
    }
    l.problem(line, key, p.message);
  }
}

DaemonConfig load_table(Loader& l, const toml::table& root) {
  DaemonConfig c;
  c.origin = l.file();
  c.fdi = fdi::HealthEngineSettings{};
  l.allow_only(root, "",
               {"imu", "alignment", "can", "geometry", "noise", "fdi", "source", "node", "socket", "recorder",
                "daemon"});
  read_imu(l, root, c);
  read_alignment(l, root, c);
  std::uint32_t base_line = 0;
  if (const toml::table* t = l.table(root, "", "can")) {
    l.allow_only(*t, "can", {"base_id"});
    l.integer(*t, "can", "base_id", c.can_base_id, 0, drivers::NodeIdMap::kMaxStandardId);
    base_line = line_of(*t, "base_id");
  }
  if (const toml::table* t = l.table(root, "", "geometry")) {
    l.allow_only(*t, "geometry", {"cone_half_angle_deg"});
    l.number(*t, "geometry", "cone_half_angle_deg", c.cone_half_angle_deg, 0.0, 90.0, true);
  }
  if (const toml::table* t = l.table(root, "", "noise")) {
    l.allow_only(*t, "noise", {"sigma_mps2"});
    l.number(*t, "noise", "sigma_mps2", c.sigma_mps2, 0.0, 1000.0, true);
  }
  read_fdi(l, root, c);
  read_socket(l, root, c);
  read_recorder(l, root, c);
  read_daemon(l, root, c);
  std::map<int, NodeEntry> nodes;
  read_nodes(l, root, c, nodes);
  std::vector<SourceEntry> sources;
  read_sources(l, root, c, sources);
  if (!l.failed()) resolve(l, root, c, nodes, sources, base_line);
  return c;
}

}  // namespace

DaemonConfig load_config_text(std::string_view toml_text, const std::string& origin) {
  Loader l(origin);
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    l.problem(e.source().begin.line, "", std::string(e.description()));
    throw ConfigError(l.take_problems());
  }
  DaemonConfig c = load_table(l, root);
  if (l.failed()) throw ConfigError(l.take_problems());
  return c;
}

DaemonConfig load_config_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError({ConfigProblem{path, 0, "", "cannot open: " + std::string(std::strerror(errno))}});
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError({ConfigProblem{path, 0, "", "cannot read"}});
  return load_config_text(text.str(), path);
}

DaemonConfig embedded_default_config() { return load_config_text("", "<embedded defaults>"); }

}  // namespace rimu::daemon
