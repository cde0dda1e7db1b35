#include "tools/rimuctl/health_report.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <map>
#include <sstream>
#include <vector>

namespace rimu::rimuctl {
namespace {

std::string scalar_text(const nlohmann::json& v) {
  if (v.is_null()) return "-";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.6g", v.get<double>());
    return text;
  }
  return v.dump();
}

std::string field(const nlohmann::json& object, const char* key) {
  if (!object.is_object() || !object.contains(key)) return "-";
  return scalar_text(object.at(key));
}

// A nested object as "k=v, k=v"; an array of objects (e.g. the bus's sources) as
// "[k=v k=v; k=v k=v]"; anything deeper as compact JSON.
std::string inline_object(const nlohmann::json& object);

std::string inline_value(const nlohmann::json& value) {
  if (value.is_array() && !value.empty() &&
      std::all_of(value.begin(), value.end(), [](const auto& e) { return e.is_object(); })) {
    std::string text = "[";
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i > 0) text += "; ";
      std::string element;
      for (const auto& [key, v] : value[i].items()) {
        if (!element.empty()) element += ' ';
        element += key + "=" + (v.is_structured() ? v.dump() : scalar_text(v));
      }
      text += element;
    }
    return text + "]";
  }
  return value.is_structured() ? value.dump() : scalar_text(value);
}

std::string inline_object(const nlohmann::json& object) {
  if (!object.is_object()) return scalar_text(object);
  if (object.empty()) return "-";
  std::string text;
  for (const auto& [key, value] : object.items()) {
    if (!text.empty()) text += ", ";
    text += key + "=" + inline_value(value);
  }
  return text;
}

// Healthy states in lower case, the others in capitals: they are what the eye should catch.
std::string state_text(const std::string& state) {
  if (state == "ok" || state == "-") return state;
  std::string upper = state;
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return upper;
}

std::string fixed(double v, int decimals) {
  char text[48];
  std::snprintf(text, sizeof(text), "%.*f", decimals, v);
  return text;
}

std::string vector_text(const nlohmann::json& v) {
  if (!v.is_array()) return scalar_text(v);
  std::string text = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) text += ", ";
    text += v[i].is_number() ? fixed(v[i].get<double>(), 4) : scalar_text(v[i]);
  }
  return text + "]";
}

std::string pad(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : s + std::string(width - s.size(), ' ');
}

std::string pad_left(const std::string& s, std::size_t width) {
  return s.size() >= width ? s : std::string(width - s.size(), ' ') + s;
}

void flatten(const nlohmann::json& value, const std::string& prefix, std::map<std::string, std::string>& out) {
  if (value.is_object() && !value.empty()) {
    for (const auto& [key, child] : value.items()) flatten(child, prefix.empty() ? key : prefix + "." + key, out);
  } else if (value.is_array() && !value.empty() &&
             std::any_of(value.begin(), value.end(), [](const auto& e) { return e.is_structured(); })) {
    for (std::size_t i = 0; i < value.size(); ++i) flatten(value[i], prefix + "[" + std::to_string(i) + "]", out);
  } else {
    out[prefix] = value.is_array() ? value.dump() : scalar_text(value);
  }
}

}  // namespace

std::string render_health_table(const nlohmann::json& health) {
  std::ostringstream out;
  const nlohmann::json sensors = health.value("sensors", nlohmann::json::array());
  std::map<std::string, std::vector<std::string>> ids_by_state;
  for (const auto& s : sensors) ids_by_state[field(s, "state")].push_back(field(s, "id"));

  out << "rimud health  epoch " << field(health, "epoch") << "  at " << field(health, "time") << "  method "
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
  out << "fault: " << inline_object(health.value("fault", nlohmann::json())) << "\n";
  out << "specific force (m/s^2): " << vector_text(health.value("specific_force", nlohmann::json())) << "\n";
  out << "bus: " << inline_object(health.value("bus", nlohmann::json())) << "\n\n";

  const std::vector<std::string> header{"id", "state", "reason", "since", "fault estimate (m/s^2)", "bias (m/s^2)"};
  std::vector<std::vector<std::string>> rows;
  for (const auto& s : sensors) {
    auto number_or_field = [&s](const char* key) {
      return s.is_object() && s.contains(key) && s[key].is_number() ? fixed(s[key].get<double>(), 4) : field(s, key);
    };
    rows.push_back({field(s, "id"), state_text(field(s, "state")), field(s, "reason"), field(s, "since"),
                    number_or_field("fault_estimate"), number_or_field("bias_estimate")});
  }
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) {
    width[c] = header[c].size();
    for (const auto& r : rows) width[c] = std::max(width[c], r[c].size());
  }
  auto print_row = [&](const std::vector<std::string>& r) {
    out << pad_left(r[0], width[0]) << "  " << pad(r[1], width[1]) << "  " << pad(r[2], width[2]) << "  "
        << pad(r[3], width[3]) << "  " << pad_left(r[4], width[4]) << "  " << pad_left(r[5], width[5]) << "\n";
  };
  print_row(header);
  for (const auto& r : rows) print_row(r);
  return out.str();
}

std::string render_health_line(const nlohmann::json& health) {
  std::ostringstream out;
  out << field(health, "time") << "  epoch " << field(health, "epoch") << " ";
  for (const auto& s : health.value("sensors", nlohmann::json::array())) {
    const std::string state = field(s, "state");
    out << " " << field(s, "id") << ":" << state_text(state);
    if (state != "ok") out << "(" << field(s, "reason") << ")";
  }
  return out.str();
}

std::string render_flat(const nlohmann::json& object) {
  std::map<std::string, std::string> lines;
  flatten(object, "", lines);
  std::size_t width = 0;
  for (const auto& [key, value] : lines) width = std::max(width, key.size());
  std::ostringstream out;
  for (const auto& [key, value] : lines) out << pad(key, width) << "  " << value << "\n";
  return out.str();
}

}  // namespace rimu::rimuctl
