#include "tools/rimuctl/health_report.hpp"

#include <gtest/gtest.h>

#include <regex>

namespace rimu::rimuctl {
namespace {

nlohmann::json sample_health() {
  return nlohmann::json::parse(R"({
    "class":"HEALTH","time":"2025-12-06T05:46:40.123456Z","epoch":1234,"method":"sequential",
    "sensors":[
      {"id":1,"state":"ok","reason":"none","since":null,"fault_estimate":0.0,"confidence":0.954,"in_use":true},
      {"id":2,"state":"suspect","reason":"parity_single","since":"2025-12-06T05:46:39.000000Z","fault_estimate":0.051,
       "confidence":0.6,"in_use":true},
      {"id":3,"state":"faulty","reason":"parity_double","since":"2025-12-06T05:46:40.000000Z","fault_estimate":-1.25,
       "fault_sigma":0.004,"onset":"2025-12-06T05:46:39.500000Z","bias_estimate":0.0031,"confidence":0.99,"in_use":false},
      {"id":4,"state":"stale","reason":"no_data","since":"2025-12-06T05:46:30.000000Z"},
      {"id":5,"state":"settling","reason":"clock_settling","confidence":0.2,"in_use":false,"sigma_mps2":0.02}
    ],
    "fault":{"capability":"single_only","not_isolable":false},
    "specific_force":[0.01,-0.02,9.81],"specific_force_sigma":[0.005,0.006,0.007],
    "warnings":[{"code":"unknown_ids","message":"frames on 0x301..0x307 look like sensor nodes","hint":"base_id = 0x300?"},
                "a plain text warning"],
    "bus":{"state":"bus_off","sources":[{"name":"can0","state":"up","level":"ok","error":""},{"name":"slcan","state":"retrying","level":"bus_off","error":"no device"}]}})");
}

nlohmann::json sample_config() {
  return nlohmann::json::parse(R"({"class":"CONFIG","origin":"/etc/rimud/rimud.toml","imu":{"node_count":5},
    "can":{"base_id":783},
    "source":[{"name":"can0","kind":"socketcan","interface":"can0","nodes":[1,2,3,4,5]}],
    "node":[{"id":1,"can_id":784,"sigma_mps2":0.01,"source":"can0","axis":[0.8165408118857461,0.0,0.577287712085548]},{"id":2,"can_id":785,"sigma_mps2":0.01},
            {"id":3,"can_id":786,"sigma_mps2":0.015},{"id":4,"can_id":787,"sigma_mps2":0.01},
            {"id":5,"can_id":788,"sigma_mps2":0.01}]})");
}

bool has_line(const std::string& text, const std::string& pattern) {
  return std::regex_search(text, std::regex("(^|\n)" + pattern + "(\n|$)"));
}

TEST(HealthReport, SummaryFaultForceBusAndWarnings) {
  const std::string table = render_health_table(sample_health(), sample_config());
  EXPECT_NE(table.find("epoch 1234  at 2025-12-06T05:46:40.123456Z  detector sequential"), std::string::npos) << table;
  EXPECT_NE(table.find("sensors: 5, 1 faulty (3), 1 ok, 1 settling (5), 1 stale (4), 1 suspect (2)"), std::string::npos)
      << table;
  EXPECT_NE(table.find("fault: capability=single_only, not_isolable=false"), std::string::npos) << table;
  EXPECT_NE(table.find("specific force (m/s^2): [0.0100 +/- 0.0050, -0.0200 +/- 0.0060, 9.8100 +/- 0.0070]"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("\nbus: BUS_OFF; can0 up; slcan RETRYING (bus_off): no device\n"), std::string::npos) << table;
  EXPECT_NE(table.find("\nWARNING: frames on 0x301..0x307 look like sensor nodes (base_id = 0x300?)\n"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("\nWARNING: a plain text warning\n"), std::string::npos) << table;
}

TEST(HealthReport, EachSensorsRowCarriesConfidenceUseSigmaAndMagnitude) {
  const std::string table = render_health_table(sample_health(), sample_config());
  EXPECT_TRUE(has_line(table,
                       "id  can_id  state +reason +confidence  in_use +sigma +fault \\(m/s\\^2\\) +bias \\(m/s\\^2\\) +"
                       "since +onset"))
      << table;
  EXPECT_TRUE(has_line(table, " 1  0x310   ok +none +0.954  yes +0.0100 +0.0000 +- +- +-")) << table;
  // The fault with its sigma and onset; the sigma from CONFIG; not in use in capitals.
  EXPECT_TRUE(has_line(table,
                       " 3  0x312   FAULTY +parity_double +0.990  NO +0.0150 +-1.2500 \\+/- 0.0040 +0.0031  "
                       "2025-12-06T05:46:40.000000Z  2025-12-06T05:46:39.500000Z"))
      << table;
  EXPECT_TRUE(has_line(table, " 4  0x313   STALE +no_data +- +- +0.0100 +- +- +2025-12-06T05:46:30.000000Z  -"))
      << table;
  // A state this rimuctl does not know is printed as it came; the sensor's own sigma wins.
  EXPECT_TRUE(has_line(table, " 5  0x314   SETTLING +clock_settling +0.200  NO +0.0200 .*")) << table;
}

// A value that rounds to zero has no sign: -0.0, -0.00003 and -0.00004999 print 0.0000, in
// the table, the watch line and the specific force; -0.00005 rounds away from zero and keeps it.
TEST(HealthReport, EstimatesThatRoundToZeroPrintWithoutASign) {
  const auto health = nlohmann::json::parse(R"({"class":"HEALTH","epoch":7,
    "sensors":[
      {"id":1,"state":"ok","reason":"none","fault_estimate":-0.0,"fault_sigma":0.0,"bias_estimate":-0.00003},
      {"id":2,"state":"faulty","reason":"parity_single","fault_estimate":-0.00004999,"fault_sigma":-0.0,
       "bias_estimate":-0.0},
      {"id":3,"state":"ok","reason":"none","fault_estimate":0.0,"bias_estimate":-0.00006}],
    "specific_force":[-0.00001,-0.0,9.81],"specific_force_sigma":[0.001,0.001,0.001]})");
  const std::string table = render_health_table(health);
  EXPECT_EQ(table.find("-0.0000"), std::string::npos) << table;
  EXPECT_TRUE(has_line(table, " 1  -       ok +none .* 0.0000 \\+/- 0.0000 +0.0000 .*")) << table;
  EXPECT_TRUE(has_line(table, " 2  -       FAULTY +parity_single .* 0.0000 \\+/- 0.0000 +0.0000 .*")) << table;
  EXPECT_TRUE(has_line(table, " 3  -       ok +none .* -0.0001 .*")) << table;
  EXPECT_NE(table.find("[0.0000 +/- 0.0010, 0.0000 +/- 0.0010, 9.8100 +/- 0.0010]"), std::string::npos) << table;
  const std::string line = render_health_line(health);
  EXPECT_NE(line.find("2:FAULTY(parity_single 0.0000 +/- 0.0000)"), std::string::npos) << line;
}

TEST(HealthReport, WithoutConfigurationTheIdentifiersAndSigmasAreDashes) {
  const std::string table = render_health_table(sample_health());
  EXPECT_TRUE(has_line(table, " 1  -       ok +none +0.954  yes +- +0.0000 +- +- +-")) << table;
}

TEST(HealthReport, MissingFieldsAreDashesNotCrashes) {
  const std::string table = render_health_table(nlohmann::json{{"class", "HEALTH"}, {"sensors", {{{"id", 1}}}}});
  EXPECT_NE(table.find("epoch -  at -  detector -"), std::string::npos) << table;
  EXPECT_NE(table.find("fault: -"), std::string::npos) << table;
  EXPECT_NE(render_health_table(nlohmann::json::object()).find("sensors: 0"), std::string::npos);
  EXPECT_NO_THROW(render_health_table(nlohmann::json{{"sensors", 5}}));
  EXPECT_NO_THROW(render_health_table(sample_health(), nlohmann::json{{"node", 3}}));
  EXPECT_NO_THROW(render_stats(nlohmann::json{{"nodes", {1, 2}}, {"bus", 3}}));
}

TEST(HealthReport, WatchLineCarriesTheMagnitudesOfTheUnhealthy) {
  const std::string line = render_health_line(sample_health());
  EXPECT_EQ(line,
            "2025-12-06T05:46:40.123456Z  epoch 1234  1:ok 2:SUSPECT(parity_single 0.0510) "
            "3:FAULTY(parity_double -1.2500 +/- 0.0040) 4:STALE(no_data) 5:SETTLING(clock_settling)"
            "  bus BUS_OFF; can0 up; slcan RETRYING (bus_off): no device");
}

TEST(HealthReport, StatsGroupedPerNodeFromOneAndPerSource) {
  const auto stats = nlohmann::json::parse(R"({"class":"STATS","time":null,"epochs":9,"missing":2,
    "frames":{"total":{"samples":10,"unknown_id":2},"not_samples":2},
    "sources":[{"name":"can0","frames":{"samples":10},"level":"ok","state":"up","received":12}],
    "bus":{"state":"ok","sources":[{"name":"can0","state":"up","level":"ok","error":""}]},
    "nodes":[{"id":1,"samples":5,"lost":0,"clock":{"valid":true,"offset_ns":-3}},{"id":2,"samples":5,"lost":1}]})");
  const std::string text = render_stats(stats);
  EXPECT_NE(text.find("rimud stats  at -  epochs 9  missing 2\n"), std::string::npos) << text;
  EXPECT_TRUE(std::regex_search(text, std::regex("\nframes:\n  not_samples +2\n  total.samples +10\n"))) << text;
  EXPECT_NE(text.find("\nbus: ok; can0 up\n"), std::string::npos) << text;
  EXPECT_TRUE(has_line(text, "  source +can0")) << text;
  EXPECT_TRUE(has_line(text, "  received +12")) << text;
  EXPECT_TRUE(has_line(text, "  node +1 +2")) << text;
  EXPECT_TRUE(has_line(text, "  lost +0 +1")) << text;
  EXPECT_TRUE(has_line(text, "  clock.offset_ns +-3 +-")) << text;
  EXPECT_EQ(text.find("nodes[0]"), std::string::npos) << text;
}

TEST(HealthReport, ConfigIdentifiersInHexAndNodesAsColumns) {
  const std::string text = render_config(sample_config());
  EXPECT_TRUE(has_line(text, "can.base_id +0x30F")) << text;
  EXPECT_TRUE(has_line(text, "  node +1 +2 +3 +4 +5")) << text;
  EXPECT_TRUE(has_line(text, "  can_id +0x310 +0x311 +0x312 +0x313 +0x314")) << text;
  EXPECT_TRUE(has_line(text, "  source +can0")) << text;
  EXPECT_TRUE(has_line(text, "  axis +\\[0.8165,0,0.5773\\] +- +- +- +-")) << text;
  EXPECT_EQ(text.find("783"), std::string::npos) << text;
}

TEST(HealthReport, FlatRenderingCountsArraysFromOne) {
  const auto stats = nlohmann::json::parse(
      R"({"class":"STATS","frames":{"sample":10,"error":2},"nodes":[{"id":1,"offset_us":-3.5}],"bus":"ok","v":[1,2]})");
  EXPECT_EQ(render_flat(stats),
            "bus                 ok\n"
            "class               STATS\n"
            "frames.error        2\n"
            "frames.sample       10\n"
            "nodes[1].id         1\n"
            "nodes[1].offset_us  -3.5\n"
            "v                   [1,2]\n");
}

}  // namespace
}  // namespace rimu::rimuctl
