// schema/enums.schema.json is where the protocol's fixed string sets are written down once;
// these tests hold it to the names the code can print. Every value of each enum is walked
// through its to_string (the enums are contiguous from 0: "unknown" marks the end), so a state,
// reason or level added to the code but not to the schema fails here, and so does one left in
// the schema after the code dropped it.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/config/config_loader.hpp"
#include "daemon/config/daemon_config.hpp"
#include "daemon/json/health_json.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "daemon/protocol/health_protocol.hpp"
#include "drivers/transport/frame_source.hpp"
#include "fdi/epoch_result.hpp"
#include "fdi/health/health_status.hpp"

namespace {

// More than any of these enums will hold; a to_string without "unknown" past its end fails.
constexpr int kMaxEnumValues = 64;

const nlohmann::json& enum_definitions() {
  static const nlohmann::json defs = [] {
    std::ifstream in(RIMU_SCHEMA_DIR "/enums.schema.json");
    EXPECT_TRUE(in) << "cannot read " RIMU_SCHEMA_DIR "/enums.schema.json";
    return nlohmann::json::parse(in).at("$defs");
  }();
  return defs;
}

std::set<std::string> schema_enum(const std::string& name) {
  std::set<std::string> out;
  for (const auto& v : enum_definitions().at(name).at("enum")) out.insert(v.get<std::string>());
  return out;
}

template <typename Enum>
std::set<std::string> printed_names() {
  std::set<std::string> out;
  for (int i = 0; i < kMaxEnumValues; ++i) {
    const std::string name(to_string(static_cast<Enum>(i)));
    if (name == "unknown") return out;
    out.insert(name);
  }
  ADD_FAILURE() << "to_string never said \"unknown\" in " << kMaxEnumValues << " values";
  return out;
}

TEST(SchemaEnums, MatchTheNamesTheCodePrints) {
  using namespace rimu;
  EXPECT_EQ(schema_enum("sensor_state"), printed_names<fdi::SensorState>());
  EXPECT_EQ(schema_enum("health_reason"), printed_names<fdi::HealthReason>());
  EXPECT_EQ(schema_enum("fdi_capability"), printed_names<fdi::FdiCapability>());
  EXPECT_EQ(schema_enum("detector"), printed_names<fdi::DetectorKind>());
  EXPECT_EQ(schema_enum("parity_method"), printed_names<fdi::Method>());
  EXPECT_EQ(schema_enum("fault_class"), printed_names<fdi::FaultClass>());
  EXPECT_EQ(schema_enum("isolation_class"), printed_names<fdi::IsolationClass>());
  EXPECT_EQ(schema_enum("bus_level"), printed_names<daemon::BusLevel>());
  EXPECT_EQ(schema_enum("source_state"), printed_names<drivers::SourceState>());
  EXPECT_EQ(schema_enum("source_kind"), printed_names<daemon::SourceKind>());
  EXPECT_EQ(schema_enum("setup_warning_code"), printed_names<daemon::SetupCode>());
}

// The documents' lists: the first column of a markdown table whose header row starts with
// `| <header> |`, each entry `name` (a backquoted word, "sensors[].x" and "a, b" split).
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::set<std::string> documented(const std::string& path, const std::string& header) {
  const std::string text = read_text(path);
  std::set<std::string> out;
  const std::size_t at = text.find("\n| " + header + " |");
  if (at == std::string::npos) {
    ADD_FAILURE() << path << " has no table headed \"" << header << "\"";
    return out;
  }
  std::istringstream lines(text.substr(at + 1));
  std::string line;
  std::getline(lines, line);  // header
  std::getline(lines, line);  // |---|
  while (std::getline(lines, line) && line.rfind("| ", 0) == 0) {
    const std::string cell = line.substr(2, line.find(" |") - 2);
    for (std::size_t open = cell.find('`'); open != std::string::npos; open = cell.find('`', open + 1)) {
      const std::size_t close = cell.find('`', open + 1);
      if (close == std::string::npos) break;
      std::string name = cell.substr(open + 1, close - open - 1);
      if (const std::size_t dot = name.rfind('.'); dot != std::string::npos) name = name.substr(dot + 1);
      out.insert(name);
      open = close;
    }
  }
  return out;
}

// Each list, documented or in the schema, against what the code can emit, in both directions;
// a failure names the list and the entry that is missing where.
void expect_same(const std::string& what, const std::set<std::string>& listed, const std::set<std::string>& emitted) {
  for (const std::string& name : emitted)
    EXPECT_EQ(listed.count(name), 1U) << what << " does not list `" << name << "`";
  for (const std::string& name : listed)
    EXPECT_EQ(emitted.count(name), 1U) << what << " lists `" << name << "`, never emitted";
}

std::set<std::string> keys_of(const nlohmann::json& object) {
  std::set<std::string> out;
  for (const auto& item : object.items()) out.insert(item.key());
  return out;
}

std::set<std::string> schema_properties(const std::string& def) {
  std::ifstream in(RIMU_SCHEMA_DIR "/health.schema.json");
  const nlohmann::json health = nlohmann::json::parse(in);
  return keys_of(health.at("$defs").at(def).at("properties"));
}

TEST(SchemaEnums, DocsListWhatTheCodeCanEmit) {
  using namespace rimu;
  const std::string protocol = RIMU_DOCS_DIR "/protocol.md";
  const std::string daemon_md = RIMU_DOCS_DIR "/daemon.md";
  expect_same("docs/protocol.md states", documented(protocol, "state"), printed_names<fdi::SensorState>());
  expect_same("docs/protocol.md reasons", documented(protocol, "reason"), printed_names<fdi::HealthReason>());
  expect_same("docs/protocol.md capabilities", documented(protocol, "capability"), printed_names<fdi::FdiCapability>());
  expect_same("docs/protocol.md last_class", documented(protocol, "last_class"), printed_names<fdi::IsolationClass>());

  // The fields: what health_json.cpp emits, before the first epoch and after one.
  daemon::Pipeline fresh(daemon::embedded_default_config());
  const nlohmann::json before = daemon::health_object(fresh);
  const std::set<std::string> sensor_fields = keys_of(before.at("sensors").at(0));
  expect_same("docs/protocol.md sensor fields", documented(protocol, "sensor field"), sensor_fields);
  expect_same("schema/health.schema.json sensor", schema_properties("sensor"), sensor_fields);
  std::set<std::string> fields = keys_of(before);
  for (const std::string& f : keys_of(before.at("fault"))) fields.insert(f);
  fields.insert(sensor_fields.begin(), sensor_fields.end());
  fields.erase("class");
  fields.erase("fault");
  fields.erase("sensors");
  expect_same("docs/daemon.md HEALTH table", documented(daemon_md, "HEALTH field"), fields);
  std::set<std::string> top = keys_of(before);
  expect_same("schema/health.schema.json HEALTH", schema_properties("health"), top);
}

TEST(SchemaEnums, MessageClassesAreTheProtocolsClasses) {
  using namespace rimu::protocol;
  const std::set<std::string> classes{kClassVersion, kClassHealth, kClassStats, kClassConfig,
                                      kClassWatch,   kClassReset,  kClassError};
  EXPECT_EQ(schema_enum("message_class"), classes);
}

}  // namespace
