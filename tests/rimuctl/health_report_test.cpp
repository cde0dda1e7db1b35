#include "tools/rimuctl/health_report.hpp"

#include <gtest/gtest.h>

namespace rimu::rimuctl {
namespace {

nlohmann::json sample_health() {
  return nlohmann::json::parse(R"({
    "class":"HEALTH","time":"2025-12-06T05:46:40.123456Z","epoch":1234,"method":"modified_epsa",
    "sensors":[
      {"id":1,"state":"ok","reason":"none","since":"2025-12-06T05:40:00.000000Z","fault_estimate":0.0},
      {"id":2,"state":"suspect","reason":"parity_single","since":"2025-12-06T05:46:39.000000Z","fault_estimate":0.051},
      {"id":3,"state":"faulty","reason":"parity_double","since":"2025-12-06T05:46:40.000000Z","fault_estimate":-1.25,"bias_estimate":0.0031},
      {"id":4,"state":"stale","reason":"no_data","since":"2025-12-06T05:46:30.000000Z"}
    ],
    "fault":{"capability":"single_only","not_isolable":false},
    "specific_force":[0.01,-0.02,9.81],
    "bus":{"state":"ok","sources":[{"name":"can0","state":"up","level":"ok","error":""},{"name":"slcan","state":"retrying","level":"bus_off","error":"no device"}]}})");
}

TEST(HealthReport, TableShowsEverySensorAndFlagsTheUnhealthy) {
  const std::string table = render_health_table(sample_health());
  EXPECT_NE(table.find("epoch 1234  at 2025-12-06T05:46:40.123456Z  method modified_epsa"), std::string::npos) << table;
  EXPECT_NE(table.find("sensors: 4, 1 faulty (3), 1 ok, 1 stale (4), 1 suspect (2)"), std::string::npos) << table;
  EXPECT_NE(table.find("fault: capability=single_only, not_isolable=false"), std::string::npos) << table;
  EXPECT_NE(table.find("specific force (m/s^2): [0.0100, -0.0200, 9.8100]"), std::string::npos) << table;
  EXPECT_NE(table.find("bus: sources=[error= level=ok name=can0 state=up; error=no device level=bus_off name=slcan "
                       "state=retrying], state=ok"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("id  state    reason         since                        fault estimate (m/s^2)  bias (m/s^2)"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find(" 3  FAULTY   parity_double  2025-12-06T05:46:40.000000Z                 -1.2500        0.0031"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find(" 1  ok       none"), std::string::npos) << table;
  EXPECT_NE(table.find(" 4  STALE    no_data        2025-12-06T05:46:30.000000Z                       -"),
            std::string::npos)
      << table;
}

TEST(HealthReport, MissingFieldsAreDashesNotCrashes) {
  const std::string table = render_health_table(nlohmann::json{{"class", "HEALTH"}, {"sensors", {{{"id", 1}}}}});
  EXPECT_NE(table.find("epoch -  at -  method -"), std::string::npos) << table;
  EXPECT_NE(table.find("fault: -"), std::string::npos) << table;
  EXPECT_NE(render_health_table(nlohmann::json::object()).find("sensors: 0"), std::string::npos);
  EXPECT_NO_THROW(render_health_table(nlohmann::json{{"sensors", 5}}));
}

TEST(HealthReport, WatchLineIsOneLineWithReasonsForTheUnhealthy) {
  const std::string line = render_health_line(sample_health());
  EXPECT_EQ(line,
            "2025-12-06T05:46:40.123456Z  epoch 1234  1:ok 2:SUSPECT(parity_single) "
            "3:FAULTY(parity_double) 4:STALE(no_data)");
}

TEST(HealthReport, FlatRenderingOfNestedCounters) {
  const auto stats = nlohmann::json::parse(
      R"({"class":"STATS","frames":{"sample":10,"error":2},"nodes":[{"id":1,"offset_us":-3.5}],"bus":"ok","v":[1,2]})");
  EXPECT_EQ(render_flat(stats),
            "bus                 ok\n"
            "class               STATS\n"
            "frames.error        2\n"
            "frames.sample       10\n"
            "nodes[0].id         1\n"
            "nodes[0].offset_us  -3.5\n"
            "v                   [1,2]\n");
}

}  // namespace
}  // namespace rimu::rimuctl
