// The page renderer (daemon/metrics/metrics_text.hpp), white-box: a pipeline that has run the
// bundled sample log (a bias step on node 3) rendered in both formats, and docs/daemon.md's
// metric list against the families on the page.

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "daemon/config/config_loader.hpp"
#include "daemon/metrics/metrics_text.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "replay/candump/candump_reader.hpp"

namespace rimu::daemon::metrics {
namespace {

Pipeline& sample_pipeline() {
  static Pipeline* pipeline = [] {
    auto* p = new Pipeline(embedded_default_config());
    replay::CandumpReader reader(RIMUD_SAMPLE_LOG);
    replay::CandumpRecord rec;
    while (reader.next(rec)) p->receive(drivers::ReceivedFrame{rec.frame, rec.time_ns, 0});
    return p;
  }();
  return *pipeline;
}

std::string page(const Pipeline& p, TextFormat format, EndpointCounters counters = {}) {
  std::string out;
  render(p, BuildInfo{"9.9.9"}, counters, format, out);
  return out;
}

// "name{labels} value" lines: name+labels -> value.
std::map<std::string, std::string> samples_of(const std::string& text) {
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::size_t space = line.rfind(' ');
    out[line.substr(0, space)] = line.substr(space + 1);
  }
  return out;
}

TEST(MetricsText, TheSampleLogsFaultySensorIsOnThePage) {
  const Pipeline& p = sample_pipeline();
  ASSERT_EQ(p.health().sensors[2].state, fdi::SensorState::faulty);
  for (const TextFormat f : {TextFormat::openmetrics, TextFormat::prometheus_0_0_4}) {
    const auto s = samples_of(page(p, f));
    EXPECT_EQ(s.at(R"(rimud_sensor_state{sensor="3",node="0x103",state="faulty"})"), "1");
    EXPECT_EQ(s.at(R"(rimud_sensor_state{sensor="3",node="0x103",state="ok"})"), "0");
    EXPECT_EQ(s.at(R"(rimud_sensor_state{sensor="1",node="0x101",state="ok"})"), "1");
    EXPECT_EQ(s.at(R"(rimud_sensor_isolations_total{sensor="3",node="0x103"})"), "1");
    EXPECT_EQ(s.at("rimud_isolations_total"), "1");
    EXPECT_EQ(s.at("rimud_epochs_total"), std::to_string(p.epochs()));
    EXPECT_EQ(s.at(R"(rimud_build_info{version="9.9.9",detector="sequential"})"), "1");
    EXPECT_EQ(s.at(R"(rimud_bus_state{source="can0",state="ok"})"), "1");
    EXPECT_EQ(s.at(R"(rimud_samples_total{source="can0"})"), std::to_string(p.router().traffic()[0].frames.samples));
    EXPECT_GT(std::stod(s.at(R"(rimud_sensor_fault_estimate_meters_per_second_squared{sensor="3",node="0x103"})")),
              0.04);
    // Exactly one state per sensor.
    for (int k = 1; k <= 7; ++k) {
      int ones = 0;
      for (const char* st : {"ok", "suspect", "faulty", "stale", "invalid", "settling"}) {
        ones += s.at("rimud_sensor_state{sensor=\"" + std::to_string(k) + "\",node=\"0x10" + std::to_string(k) +
                     "\",state=\"" + st + "\"}") == "1";
      }
      EXPECT_EQ(ones, 1) << k;
    }
  }
}

TEST(MetricsText, BeforeTheFirstEpochEverySensorIsSettling) {
  const Pipeline fresh(embedded_default_config());
  const auto s = samples_of(page(fresh, TextFormat::openmetrics));
  EXPECT_EQ(s.at(R"(rimud_sensor_state{sensor="5",node="0x105",state="settling"})"), "1");
  EXPECT_EQ(s.at(R"(rimud_sensor_state{sensor="5",node="0x105",state="stale"})"), "0");
  EXPECT_EQ(s.at(R"(rimud_fdi_capability{capability="settling"})"), "1");
  EXPECT_EQ(s.at("rimud_epochs_total"), "0");
}

TEST(MetricsText, OpenMetricsHasUnitsAndEofAndThe004TextHasNeither) {
  const Pipeline& p = sample_pipeline();
  const std::string om = page(p, TextFormat::openmetrics);
  const std::string text = page(p, TextFormat::prometheus_0_0_4);
  EXPECT_TRUE(om.ends_with("\n# EOF\n"));
  EXPECT_NE(om.find("# TYPE rimud_epochs counter\n"), std::string::npos);
  EXPECT_NE(om.find("# TYPE rimud_build info\n"), std::string::npos);
  EXPECT_NE(om.find("# UNIT rimud_epoch_latency_seconds seconds\n"), std::string::npos);
  EXPECT_EQ(text.find("# EOF"), std::string::npos);
  EXPECT_EQ(text.find("# UNIT"), std::string::npos);
  EXPECT_NE(text.find("# TYPE rimud_epochs_total counter\n"), std::string::npos);
  EXPECT_NE(text.find("# TYPE rimud_build_info gauge\n"), std::string::npos);
  // Every family has its HELP and TYPE once, in the table's order.
  std::size_t at = 0;
  for (const MetricFamily& f : metric_families()) {
    const std::size_t help = om.find("# HELP " + std::string(f.name) + " ", at);
    ASSERT_NE(help, std::string::npos) << f.name;
    EXPECT_EQ(om.find("# HELP " + std::string(f.name) + " ", help + 1), std::string::npos) << f.name;
    EXPECT_NE(om.find("# TYPE " + std::string(f.name) + " " + std::string(to_string(f.type)) + "\n", help),
              std::string::npos);
    if (!f.unit.empty()) {
      EXPECT_TRUE(f.name.ends_with("_" + std::string(f.unit))) << f.name;
    }
    at = help;
  }
}

TEST(MetricsText, HistogramBucketsAreCumulativeAndEndAtTheCount) {
  Pipeline p(embedded_default_config());
  for (const std::int64_t ns : {5'000, 40'000, 40'000, 3'000'000, 2'000'000'000}) p.record_push_latency(ns);
  const auto s = samples_of(page(p, TextFormat::openmetrics));
  EXPECT_EQ(s.at(R"(rimud_epoch_latency_seconds_bucket{le="1e-05"})"), "1");
  EXPECT_EQ(s.at(R"(rimud_epoch_latency_seconds_bucket{le="5e-05"})"), "3");
  EXPECT_EQ(s.at(R"(rimud_epoch_latency_seconds_bucket{le="0.005"})"), "4");
  EXPECT_EQ(s.at(R"(rimud_epoch_latency_seconds_bucket{le="1"})"), "4");
  EXPECT_EQ(s.at(R"(rimud_epoch_latency_seconds_bucket{le="+Inf"})"), "5");
  EXPECT_EQ(s.at("rimud_epoch_latency_seconds_count"), "5");
  EXPECT_NEAR(std::stod(s.at("rimud_epoch_latency_seconds_sum")), 2.003085, 1e-9);
}

TEST(MetricsText, LabelValuesAreEscaped) {
  DaemonConfig c = embedded_default_config();
  c.sources[0].name = "a\"b\\c";
  for (NodeConfig& n : c.nodes) n.source = c.sources[0].name;
  const Pipeline p(c);
  EXPECT_NE(page(p, TextFormat::openmetrics).find(R"(rimud_bus_state{source="a\"b\\c",state="ok"})"),
            std::string::npos);
}

TEST(MetricsText, FormatFollowsAccept) {
  EXPECT_EQ(negotiate_format("application/openmetrics-text;version=1.0.0"), TextFormat::openmetrics);
  EXPECT_EQ(negotiate_format("text/plain"), TextFormat::prometheus_0_0_4);
  EXPECT_EQ(negotiate_format("*/*"), TextFormat::prometheus_0_0_4);
  EXPECT_TRUE(content_type(TextFormat::openmetrics).starts_with("application/openmetrics-text; version=1.0.0"));
}

// docs/daemon.md's "Metrics" table: one row per family, `name` | type | unit | labels, in the
// page's order. A family added to the code and not to the docs (or the other way) fails here.
TEST(MetricsText, TheDocsListEveryFamilyOnThePage) {
  std::ifstream doc(RIMU_DAEMON_DOC);
  ASSERT_TRUE(doc) << RIMU_DAEMON_DOC;
  const std::regex row(R"(^\| `([a-z_]+)` \| ([a-z]+) \| ([a-z_]*) \| ([a-z_, ]*) \| (.*) \|$)");
  std::vector<std::string> documented;
  std::string line;
  bool in_section = false;
  while (std::getline(doc, line)) {
    if (line.starts_with("## ")) in_section = line == "## Metrics";
    std::smatch m;
    if (in_section && std::regex_search(line, m, row))
      documented.push_back(m[1].str() + " " + m[2].str() + " " + m[3].str() + " " + m[4].str() + " " + m[5].str());
  }
  const std::string om = page(sample_pipeline(), TextFormat::openmetrics);
  std::vector<std::string> rendered;
  std::istringstream in(om);
  std::map<std::string, std::string> units;
  std::vector<std::pair<std::string, std::string>> types;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, std::regex(R"(# TYPE (\S+) (\S+))"))) types.emplace_back(m[1], m[2]);
    if (std::regex_match(line, m, std::regex(R"(# UNIT (\S+) (\S+))"))) units[m[1]] = m[2];
  }
  std::size_t i = 0;
  for (const auto& [name, type] : types) {
    const std::string labels = i < metric_families().size() ? std::string(metric_families()[i].labels) : "?";
    const std::size_t help_at = om.find("# HELP " + name + " ");
    const std::size_t help_from = help_at + 8 + name.size();
    const std::string help = help_at == std::string::npos ? "?"
                                                          : om.substr(help_from, om.find('\n', help_from) - help_from);
    rendered.push_back(name + " " + type + " " + units[name] + " " + labels + " " + help);
    ++i;
  }
  EXPECT_EQ(documented, rendered);
}

}  // namespace
}  // namespace rimu::daemon::metrics
