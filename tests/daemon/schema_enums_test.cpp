// schema/enums.schema.json is where the protocol's fixed string sets are written down once;
// these tests hold it to the names the code can print. Every value of each enum is walked
// through its to_string (the enums are contiguous from 0: "unknown" marks the end), so a state,
// reason or level added to the code but not to the schema fails here, and so does one left in
// the schema after the code dropped it.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/config/daemon_config.hpp"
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
  EXPECT_EQ(schema_enum("bus_level"), printed_names<daemon::BusLevel>());
  EXPECT_EQ(schema_enum("source_state"), printed_names<drivers::SourceState>());
  EXPECT_EQ(schema_enum("source_kind"), printed_names<daemon::SourceKind>());
  EXPECT_EQ(schema_enum("setup_warning_code"), printed_names<daemon::SetupCode>());
}

TEST(SchemaEnums, MessageClassesAreTheProtocolsClasses) {
  using namespace rimu::protocol;
  const std::set<std::string> classes{kClassVersion, kClassHealth, kClassStats, kClassConfig,
                                      kClassWatch,   kClassReset,  kClassError};
  EXPECT_EQ(schema_enum("message_class"), classes);
}

}  // namespace
