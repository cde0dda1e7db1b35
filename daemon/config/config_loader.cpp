#include "daemon/config/config_loader.hpp"

#include <cerrno>
#include <fstream>
#include <sstream>
#include <system_error>

#include <toml++/toml.h>

#include "daemon/config/config_steps.hpp"

namespace rimu::daemon {
namespace {

// The steps of config_steps.hpp in order; the cross-checks only when the tables read cleanly.
DaemonConfig read_document(ProblemList& problems, const toml::table& document) {
  DaemonConfig c;
  c.origin = problems.file();
  c.fdi = fdi::HealthEngineSettings{};
  const StrictTable root = problems.root(document);
  root.allow_only({"imu", "alignment", "can", "geometry", "noise", "fdi", "source", "node", "socket", "recorder",
                   "metrics", "daemon"});
  read_measurement_settings(root, c);
  read_service_settings(root, c);
  const NodeEntries nodes = read_nodes(root, c);
  std::vector<SourceEntry> sources = read_sources(root, c);
  if (problems.failed()) return c;
  resolve_nodes(problems, document, c, nodes);
  resolve_sources(problems, c, sources);
  report_layer_problems(problems, document, c, nodes);
  return c;
}

}  // namespace

DaemonConfig load_config_text(std::string_view toml_text, const std::string& origin) {
  ProblemList problems(origin);
  toml::table document;
  try {
    document = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    problems.add(e.source().begin.line, "", std::string(e.description()));
    throw ConfigError(problems.take());
  }
  DaemonConfig c = read_document(problems, document);
  if (problems.failed()) throw ConfigError(problems.take());
  return c;
}

DaemonConfig load_config_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError({ConfigProblem{path, 0, "", "cannot open: " + std::generic_category().message(errno)}});
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError({ConfigProblem{path, 0, "", "cannot read"}});
  return load_config_text(text.str(), path);
}

DaemonConfig embedded_default_config() { return load_config_text("", "<embedded defaults>"); }

}  // namespace rimu::daemon
