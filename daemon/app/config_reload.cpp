#include "daemon/app/config_reload.hpp"

#include <algorithm>
#include <array>

#include <nlohmann/json.hpp>

#include "daemon/config/config_error.hpp"
#include "daemon/config/config_loader.hpp"
#include "daemon/config/config_render.hpp"

namespace rimu::daemon {
namespace {

using nlohmann::json;

// Arrays of tables (node, source) by index, arrays of values (axis, admin_groups) whole.
void flatten(const json& j, const std::string& path, std::vector<std::pair<std::string, json>>& out) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) flatten(v, path.empty() ? k : path + "." + k, out);
  } else if (j.is_array() && !j.empty() && j.front().is_object()) {
    for (std::size_t i = 0; i < j.size(); ++i) flatten(j[i], path + "[" + std::to_string(i) + "]", out);
  } else {
    out.emplace_back(path, j);
  }
}

std::vector<std::pair<std::string, json>> settings_of(const DaemonConfig& c) {
  json j = config_object(c);
  j.erase("class");
  j.erase("origin");
  std::vector<std::pair<std::string, json>> out;
  flatten(j, "", out);
  return out;
}

std::string joined(const std::vector<std::string>& keys) {
  std::string s;
  for (const std::string& k : keys) s += (s.empty() ? "" : ", ") + k;
  return s;
}

// The key of a node's own setting without its index: "node[3].axis" -> "node.axis".
std::string without_index(std::string_view key) {
  std::string s(key);
  const auto open = s.find('[');
  const auto close = s.find(']');
  if (open != std::string::npos && close != std::string::npos && close > open) s.erase(open, close - open + 1);
  return s;
}

}  // namespace

std::vector<std::string> changed_keys(const DaemonConfig& running, const DaemonConfig& fresh) {
  const auto a = settings_of(running);
  const auto b = settings_of(fresh);
  std::vector<std::string> keys;
  for (const auto& [k, v] : a) {
    const auto it = std::find_if(b.begin(), b.end(), [&](const auto& e) { return e.first == k; });
    if (it == b.end() || it->second != v) keys.push_back(k);
  }
  for (const auto& [k, v] : b) {
    if (std::none_of(a.begin(), a.end(), [&](const auto& e) { return e.first == k; })) keys.push_back(k);
  }
  return keys;
}

bool runtime_changeable(std::string_view key) {
  // What only the health engine (FDI settings, noise model, geometry) or the recorder reads.
  static constexpr std::array<std::string_view, 4> kTables{"fdi.", "noise.", "geometry.", "recorder."};
  static constexpr std::array<std::string_view, 3> kNodeKeys{"node.axis", "node.axis_from", "node.sigma_mps2"};
  for (std::string_view t : kTables) {
    if (key.substr(0, t.size()) == t) return true;
  }
  if (key.substr(0, 5) != "node[") return false;
  const std::string k = without_index(key);
  return std::find(kNodeKeys.begin(), kNodeKeys.end(), k) != kNodeKeys.end();
}

ReloadPlan plan_reload(const DaemonConfig& running, const std::string& path) {
  ReloadPlan plan;
  DaemonConfig fresh;
  try {
    fresh = load_config_file(path);
  } catch (const ConfigError& e) {
    plan.outcome = ReloadPlan::Outcome::invalid;
    std::string why = e.what();
    std::replace(why.begin(), why.end(), '\n', ' ');
    plan.message = path + " is not valid, running configuration kept: " + why;
    return plan;
  }
  plan.changed = changed_keys(running, fresh);
  for (const std::string& k : plan.changed) {
    if (!runtime_changeable(k)) plan.restart_only.push_back(k);
    if (k.rfind("recorder.", 0) == 0) plan.recorder_changed = true;
  }
  if (plan.changed.empty()) {
    plan.outcome = ReloadPlan::Outcome::unchanged;
    plan.message = path + " unchanged";
  } else if (!plan.restart_only.empty()) {
    plan.outcome = ReloadPlan::Outcome::needs_restart;
    plan.message = path + " is valid but changes " + joined(plan.restart_only) +
                   ", which only a restart applies; running configuration kept (nothing applied)";
  } else {
    plan.outcome = ReloadPlan::Outcome::apply;
    plan.message = path + ": applied " + joined(plan.changed);
    plan.fresh = std::move(fresh);
  }
  return plan;
}

}  // namespace rimu::daemon
