#include "tools/rimuctl/health_report.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <vector>

namespace rimu::rimuctl {
namespace {

using Json = nlohmann::json;

// CAN identifiers are written in hex wherever they appear (docs/configuration.md, --check-config).
bool is_identifier_key(const std::string& key) {
  return key == "can_id" || key == "base_id" || (key.size() > 3 && key.ends_with(".can_id")) ||
         key.ends_with(".base_id");
}

std::string hex_id(const Json& v) {
  char text[24];
  std::snprintf(text, sizeof(text), "0x%03llX", static_cast<unsigned long long>(v.get<std::uint64_t>()));
  return text;
}

std::string scalar_text(const Json& v) {
  if (v.is_null()) return "-";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.6g", v.get<double>());
    return text;
  }
  return v.dump();
}

// A vector (an axis) to 4 significant digits: 17 digits of a unit vector help nobody read.
std::string number_array_text(const Json& v) {
  std::string text = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    char number[32];
    std::snprintf(number, sizeof(number), "%.4g", v[i].get<double>());
    if (i > 0) text += ',';
    text += number;
  }
  return text + "]";
}

std::string value_text(const std::string& key, const Json& v) {
  if (is_identifier_key(key) && v.is_number_unsigned()) return hex_id(v);
  if (v.is_array() && !v.empty() &&
      std::all_of(v.begin(), v.end(), [](const Json& e) { return e.is_number_float(); })) {
    return number_array_text(v);
  }
  return v.is_structured() ? v.dump() : scalar_text(v);
}

std::string field(const Json& object, const char* key) {
  if (!object.is_object() || !object.contains(key)) return "-";
  return value_text(key, object.at(key));
}

std::string inline_object(const Json& object) {
  if (!object.is_object()) return scalar_text(object);
  if (object.empty()) return "-";
  std::string text;
  for (const auto& [key, value] : object.items()) {
    if (!text.empty()) text += ", ";
    text += key + "=" + value_text(key, value);
  }
  return text;
}

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

// Healthy states in lower case, the others in capitals: they are what the eye should catch.
// `settling` too (not judged is not healthy), and states a newer daemon adds, until proven not.
std::string state_text(const std::string& state) { return state == "ok" || state == "-" ? state : upper(state); }

// A value that rounds to zero at these decimals prints as 0.0000, never -0.0000: a sign on
// nothing reads as a direction that is not there (a tracked bias of -0.00003, a -0.0).
std::string fixed(double v, int decimals) {
  char text[48];
  std::snprintf(text, sizeof(text), "%.*f", decimals, v);
  const bool rounds_to_zero = text[0] == '-' && std::strspn(text + 1, "0.") == std::strlen(text + 1);
  return rounds_to_zero ? text + 1 : text;
}

bool has_number(const Json& o, const char* key) { return o.is_object() && o.contains(key) && o[key].is_number(); }

std::string number_or_field(const Json& o, const char* key, int decimals) {
  return has_number(o, key) ? fixed(o[key].get<double>(), decimals) : field(o, key);
}

// "0.1058 +/- 0.0040" when the daemon reports the estimate's sigma, else the estimate alone.
std::string magnitude_text(const Json& sensor) {
  std::string text = number_or_field(sensor, "fault_estimate", 4);
  if (has_number(sensor, "fault_sigma")) text += " +/- " + fixed(sensor["fault_sigma"].get<double>(), 4);
  return text;
}

std::string vector_text(const Json& v, const Json& sigma) {
  if (!v.is_array()) return scalar_text(v);
  std::string text = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) text += ", ";
    text += v[i].is_number() ? fixed(v[i].get<double>(), 4) : scalar_text(v[i]);
    if (sigma.is_array() && i < sigma.size() && sigma[i].is_number())
      text += " +/- " + fixed(sigma[i].get<double>(), 4);
  }
  return text + "]";
}

std::string pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : s + std::string(width - s.size(), ' ');
}

std::string pad_left(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

// Rows of cells as aligned columns; `right[c]` right-aligns column c (numbers).
std::string columns(const std::vector<std::vector<std::string>>& rows, const std::vector<bool>& right,
                    const std::string& indent = "") {
  std::vector<std::size_t> width;
  for (const auto& r : rows) {
    width.resize(std::max(width.size(), r.size()), 0);
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());
  }
  std::string out;
  for (const auto& r : rows) {
    std::string line = indent;
    for (std::size_t c = 0; c < r.size(); ++c) {
      if (c > 0) line += "  ";
      const bool is_right = c < right.size() && right[c];
      line += is_right ? pad_left(r[c], width[c]) : (c + 1 == r.size() ? r[c] : pad(r[c], width[c]));
    }
    out += line + "\n";
  }
  return out;
}

// Flattens to "a.b" keys; arrays of objects count from 1 ("sources[1]"), as people do.
void flatten(const Json& value, const std::string& prefix, std::map<std::string, std::string>& out) {
  if (value.is_object() && !value.empty()) {
    for (const auto& [key, child] : value.items()) flatten(child, prefix.empty() ? key : prefix + "." + key, out);
  } else if (value.is_array() && !value.empty() &&
             std::any_of(value.begin(), value.end(), [](const auto& e) { return e.is_structured(); })) {
    for (std::size_t i = 0; i < value.size(); ++i) flatten(value[i], prefix + "[" + std::to_string(i + 1) + "]", out);
  } else {
    const auto dot = prefix.rfind('.');
    out[prefix] = value_text(dot == std::string::npos ? prefix : prefix.substr(dot + 1), value);
  }
}

std::string flat_lines(const Json& object, const std::string& indent) {
  std::map<std::string, std::string> lines;
  flatten(object, "", lines);
  std::vector<std::vector<std::string>> rows;
  for (const auto& [key, value] : lines) rows.push_back({key, value});
  return columns(rows, {}, indent);
}

bool is_array_of_objects(const Json& v) {
  return v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), [](const auto& e) { return e.is_object(); });
}

// An array of objects as a table with one column per element, headed by `label` (the node's
// id, the source's name; else its 1-based position), one row per flattened key.
std::string transposed(const Json& elements, const char* label, const std::string& corner) {
  std::vector<std::map<std::string, std::string>> flat(elements.size());
  std::vector<std::string> keys;
  std::vector<std::string> header{corner};
  for (std::size_t i = 0; i < elements.size(); ++i) {
    const Json& e = elements[i];
    header.push_back(e.contains(label) ? scalar_text(e[label]) : std::to_string(i + 1));
    for (const auto& [key, value] : e.items()) {
      if (key == label) continue;
      flatten(value, key, flat[i]);
    }
    for (const auto& [key, v] : flat[i]) {
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
    }
  }
  std::vector<std::vector<std::string>> rows{header};
  for (const auto& key : keys) {
    std::vector<std::string> row{key};
    for (const auto& f : flat) row.push_back(f.count(key) ? f.at(key) : "-");
    rows.push_back(std::move(row));
  }
  std::vector<bool> right(header.size(), true);
  right[0] = false;
  return columns(rows, right, "  ");
}

const Json& config_node(const Json& config, int id) {
  static const Json none;
  if (!config.is_object() || !config.contains("node") || !config["node"].is_array()) return none;
  for (const auto& n : config["node"]) {
    if (n.is_object() && n.contains("id") && n["id"] == id) return n;
  }
  return none;
}

std::string warning_text(const Json& w) {
  if (w.is_string()) return w.get<std::string>();
  if (w.is_object() && w.contains("message") && w["message"].is_string()) {
    std::string text = w["message"].get<std::string>();
    if (w.contains("hint") && w["hint"].is_string()) text += " (" + w["hint"].get<std::string>() + ")";
    return text;
  }
  return w.is_object() ? inline_object(w) : w.dump();
}

// A section of STATS or CONFIG: its own rendering for the bus and for arrays of objects.
std::string section(const std::string& key, const Json& value) {
  if (key == "bus") return "bus: " + render_bus(value) + "\n";
  if (is_array_of_objects(value)) {
    const char* label = value.front().contains("id") ? "id" : "name";
    const std::string corner = key == "nodes" || key == "node"       ? "node"
                               : key == "sources" || key == "source" ? "source"
                                                                     : key;
    return key + ":\n" + transposed(value, label, corner);
  }
  if (value.is_object()) return key + ":\n" + flat_lines(value, "  ");
  return "";
}

}  // namespace

std::string render_bus(const Json& bus) {
  if (!bus.is_object()) return scalar_text(bus);
  std::string text = state_text(field(bus, "state"));
  for (const auto& s : bus.value("sources", Json::array())) {
    if (!s.is_object()) continue;
    const std::string state = field(s, "state");
    const std::string level = field(s, "level");
    text += "; " + field(s, "name") + " " + (state == "up" ? state : upper(state));
    if (level != "ok" && level != "-") text += " (" + level + ")";
    const std::string error = field(s, "error");
    if (error != "" && error != "-") text += ": " + error;
  }
  return text;
}

std::string render_health_table(const Json& health, const Json& config) {
  std::ostringstream out;
  const Json sensors = health.value("sensors", Json::array());
  std::map<std::string, std::vector<std::string>> ids_by_state;
  for (const auto& s : sensors) ids_by_state[field(s, "state")].push_back(field(s, "id"));

  out << "rimud health  epoch " << field(health, "epoch") << "  at " << field(health, "time") << "  detector "
      << field(health, "method") << "\n";
  out << "sensors: " << sensors.size();
  for (const auto& [state, ids] : ids_by_state) {
    out << ", " << ids.size() << " " << state;
    if (state != "ok") {
      out << " (";
      for (std::size_t i = 0; i < ids.size(); ++i) out << (i ? " " : "") << ids[i];
      out << ")";
    }
  }
  out << "\n";
  out << "fault: " << inline_object(health.value("fault", Json())) << "\n";
  out << "specific force (m/s^2): "
      << vector_text(health.value("specific_force", Json()), health.value("specific_force_sigma", Json())) << "\n";
  out << "bus: " << render_bus(health.value("bus", Json())) << "\n";
  for (const auto& w : health.value("warnings", Json::array())) out << "WARNING: " << warning_text(w) << "\n";
  out << "\n";

  std::vector<std::vector<std::string>> rows{{"id", "can_id", "state", "reason", "confidence", "in_use", "sigma",
                                              "fault (m/s^2)", "bias (m/s^2)", "since", "onset"}};
  for (const auto& s : sensors) {
    const Json& node = s.is_object() && s.contains("id") && s["id"].is_number_integer()
                           ? config_node(config, s["id"].get<int>())
                           : config_node(Json(), 0);
    const std::string sigma = has_number(s, "sigma_mps2") ? number_or_field(s, "sigma_mps2", 4)
                                                          : number_or_field(node, "sigma_mps2", 4);
    const std::string in_use = !s.is_object() || !s.contains("in_use") ? "-" : s["in_use"] == true ? "yes" : "NO";
    rows.push_back({field(s, "id"), field(node, "can_id"), state_text(field(s, "state")), field(s, "reason"),
                    number_or_field(s, "confidence", 3), in_use, sigma, magnitude_text(s),
                    number_or_field(s, "bias_estimate", 4), field(s, "since"), field(s, "onset")});
  }
  out << columns(rows, {true, false, false, false, true, false, true, true, true, false, false});
  return out.str();
}

std::string render_health_line(const Json& health) {
  std::ostringstream out;
  out << field(health, "time") << "  epoch " << field(health, "epoch") << " ";
  for (const auto& s : health.value("sensors", Json::array())) {
    const std::string state = field(s, "state");
    out << " " << field(s, "id") << ":" << state_text(state);
    if (state != "ok") {
      out << "(" << field(s, "reason");
      if (has_number(s, "fault_estimate")) out << " " << magnitude_text(s);
      out << ")";
    }
  }
  if (health.contains("bus") && health["bus"].is_object() && field(health["bus"], "state") != "ok") {
    out << "  bus " << render_bus(health["bus"]);
  }
  return out.str();
}

std::string render_stats(const Json& stats) {
  std::ostringstream out;
  out << "rimud stats";
  if (stats.is_object() && stats.contains("time")) out << "  at " << field(stats, "time");
  for (const auto& [key, value] : stats.items()) {
    if (key != "class" && key != "time" && !value.is_structured()) out << "  " << key << " " << value_text(key, value);
  }
  out << "\n";
  for (const auto& [key, value] : stats.items()) out << section(key, value);
  return out.str();
}

std::string render_config(const Json& config) {
  std::ostringstream out;
  Json scalars = Json::object();
  for (const auto& [key, value] : config.items()) {
    if (key != "class" && !is_array_of_objects(value)) scalars[key] = value;
  }
  out << flat_lines(scalars, "");
  for (const auto& [key, value] : config.items()) {
    if (is_array_of_objects(value)) out << section(key, value);
  }
  return out.str();
}

std::string render_flat(const Json& object) { return flat_lines(object, ""); }

}  // namespace rimu::rimuctl
