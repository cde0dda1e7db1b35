// What FDI's geometry and the layers rimud composes would refuse (layer_checks.hpp), reported
// at the key of the file that caused it: a setting's own key, a node's axis, or, for cone
// axes, the cone's settings that made them.
#include <string>

#include "daemon/config/config_steps.hpp"
#include "daemon/config/layer_checks.hpp"
#include "fdi/configuration_error.hpp"

namespace rimu::daemon {
namespace {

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

// The geometry's refusal (rank of the axes, sigmas) goes to the first configured axis.
void report_geometry_problem(ProblemList& problems, const toml::table& root, const NodeEntries& entries,
                             const std::string& message) {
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
  problems.add(line, key, message);
}

// A problem about node axes goes to the first of them the file configures.
void report_axes_problem(ProblemList& problems, const toml::table& root, const NodeEntries& entries,
                         const LayerProblem& p) {
  for (int k : p.nodes) {
    const auto it = entries.find(k);
    if (it != entries.end() && it->second.axis) {
      problems.add(it->second.axis_line, it->second.prefix + ".axis", p.message);
      return;
    }
  }
  // Cone axes only: the cone's settings made them.
  const std::string key = root.get("geometry") != nullptr ? "geometry.cone_half_angle_deg" : "imu.node_count";
  problems.add(line_of_key(root, key), key, p.message);
}

}  // namespace

void report_layer_problems(ProblemList& problems, const toml::table& root, const DaemonConfig& c,
                           const NodeEntries& entries) {
  if (problems.failed()) return;
  // The FDI layer's own checks (rank of the axes, sigmas): its messages name the sensor.
  try {
    (void)c.geometry();
  } catch (const fdi::ConfigurationError& e) {
    report_geometry_problem(problems, root, entries, e.what());
    return;
  }
  // What the Pipeline's layers would refuse at startup, here with the key and its line.
  for (const LayerProblem& p : check_layers(c)) {
    if (p.key.empty()) {
      report_axes_problem(problems, root, entries, p);
    } else {
      problems.add(line_of_key(root, p.key), p.key, p.message);
    }
  }
}

}  // namespace rimu::daemon
