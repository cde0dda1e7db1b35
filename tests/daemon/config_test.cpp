// The configuration loader: defaults, a full file, every error path (each naming its key and
// line), and the effective configuration printing back to a file that loads the same.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "daemon/config/config_loader.hpp"
#include "daemon/config/config_render.hpp"

namespace rimu::daemon {
namespace {

ConfigProblem only_problem(const std::string& text) {
  try {
    (void)load_config_text(text, "test.toml");
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problems().size(), 1U) << e.what();
    if (e.problems().empty()) return {};
    return e.problems().front();
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

void expect_problem(const std::string& text, std::uint32_t line, const std::string& key,
                    const std::string& message_part) {
  SCOPED_TRACE(text);
  const ConfigProblem p = only_problem(text);
  EXPECT_EQ(p.file, "test.toml");
  EXPECT_EQ(p.line, line) << p.to_string();
  EXPECT_EQ(p.key, key) << p.to_string();
  EXPECT_NE(p.message.find(message_part), std::string::npos) << p.to_string();
}

TEST(ConfigDefaults, EmptyFileIsTheProtocolDefault) {
  const DaemonConfig c = load_config_text("", "empty.toml");
  EXPECT_EQ(c.node_count, 7);
  EXPECT_DOUBLE_EQ(c.sample_rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(c.epoch_rate_hz, 100.0);
  EXPECT_EQ(c.latency_budget_us, 20'000);
  EXPECT_EQ(c.can_base_id, 0x100U);
  ASSERT_EQ(c.sources.size(), 1U);
  EXPECT_EQ(c.sources[0].name, "can0");
  EXPECT_EQ(c.sources[0].kind, SourceKind::socketcan);
  EXPECT_EQ(c.sources[0].nodes, (std::vector<int>{1, 2, 3, 4, 5, 6, 7}));
  ASSERT_EQ(c.nodes.size(), 7U);
  for (int k = 1; k <= 7; ++k) {
    const NodeConfig& n = c.nodes[static_cast<std::size_t>(k - 1)];
    EXPECT_EQ(n.id, k);
    EXPECT_EQ(n.can_id, 0x100U + static_cast<std::uint32_t>(k));
    EXPECT_EQ(n.source, "can0");
    EXPECT_DOUBLE_EQ(n.sigma_mps2, 0.01);
    // protocol.md: h_k = [sin a cos t_k, sin a sin t_k, cos a], a = 54.74 deg.
    const double a = 54.74 * M_PI / 180.0;
    const double t = 2.0 * M_PI * (k - 1) / 7.0;
    EXPECT_NEAR(n.axis[0], std::sin(a) * std::cos(t), 1e-12);
    EXPECT_NEAR(n.axis[1], std::sin(a) * std::sin(t), 1e-12);
    EXPECT_NEAR(n.axis[2], std::cos(a), 1e-12);
  }
  EXPECT_TRUE(c.socket.enabled);
  EXPECT_EQ(c.socket.path, "/run/rimud/rimud.sock");
  EXPECT_EQ(c.socket.mode, 0660U);
  EXPECT_FALSE(c.recorder.enabled);
  EXPECT_EQ(c.fdi.persistence_k, fdi::HealthEngineSettings::kDefaultPersistenceK);
  EXPECT_EQ(embedded_default_config().nodes.size(), 7U);
}

constexpr const char* kFullConfig = R"(
[imu]
node_count = 6
sample_rate_hz = 1000

[alignment]
epoch_rate_hz = 500.0
latency_budget_us = 5000
stale_after_periods = 5

[can]
base_id = 0x200

[geometry]
cone_half_angle_deg = 50.0

[noise]
sigma_mps2 = 0.02

[fdi]
detector = "modified-epsa"
false_alarm_probability = 0.01
persistence_k = 2
persistence_n = 4
flat_line_epochs = 0
bias_time_constant_epochs = 5000
bias_limit_mps2 = 0.04

[fdi.sequential]
decision_margin = 10.5
false_detection_per_epoch = 1e-9

[[source]]
kind = "socketcan"
interface = "can1"
nodes = [1, 2, 3]

[[source]]
kind = "slcan"
port = "/dev/ttyUSB0"
baud = 921600
bitrate = 500000
nodes = [6, 5, 4]

[[node]]
id = 2
can_id = 0x300
sigma_mps2 = 0.05

[[node]]
id = 6
axis = [0, 0, 2]

[socket]
path = "/tmp/rimud-test.sock"
mode = 0o640
admin_groups = ["wheel"]
tcp_port = 2947

[recorder]
enabled = true
frames_path = "/tmp/frames.log"
frames_max_bytes = 1048576
journal_path = ""

[daemon]
user = "rimud"
)";

TEST(ConfigFile, EveryTableIsRead) {
  const DaemonConfig c = load_config_text(kFullConfig, "full.toml");
  EXPECT_EQ(c.origin, "full.toml");
  EXPECT_EQ(c.node_count, 6);
  EXPECT_DOUBLE_EQ(c.sample_rate_hz, 1000.0);
  EXPECT_DOUBLE_EQ(c.epoch_rate_hz, 500.0);
  EXPECT_EQ(c.latency_budget_us, 5000);
  EXPECT_EQ(c.stale_after_periods, 5);
  EXPECT_EQ(c.fdi.detector, fdi::DetectorKind::modified_epsa);
  EXPECT_EQ(c.fdi.epsa.method, fdi::Method::modified_epsa);  // the detector's (fdi.method is gone)
  EXPECT_DOUBLE_EQ(c.fdi.epsa.false_alarm_probability, 0.01);
  EXPECT_EQ(c.fdi.persistence_k, 2);
  EXPECT_EQ(c.fdi.flat_line_epochs, 0);
  EXPECT_EQ(c.fdi.bias_time_constant_epochs, 5000);
  EXPECT_DOUBLE_EQ(c.fdi.bias_limit_mps2, 0.04);
  ASSERT_EQ(c.sources.size(), 2U);
  EXPECT_EQ(c.sources[0].name, "can1");
  EXPECT_EQ(c.sources[1].name, "ttyUSB0");
  EXPECT_EQ(c.sources[1].kind, SourceKind::slcan);
  EXPECT_EQ(c.sources[1].baud, 921600);
  EXPECT_EQ(c.sources[1].bitrate_bps, 500000U);
  EXPECT_EQ(c.sources[1].nodes, (std::vector<int>{4, 5, 6}));
  ASSERT_EQ(c.nodes.size(), 6U);
  EXPECT_EQ(c.nodes[0].can_id, 0x201U);
  EXPECT_EQ(c.nodes[1].can_id, 0x300U);
  EXPECT_DOUBLE_EQ(c.nodes[1].sigma_mps2, 0.05);
  EXPECT_DOUBLE_EQ(c.nodes[0].sigma_mps2, 0.02);
  EXPECT_EQ(c.nodes[3].source, "ttyUSB0");
  EXPECT_EQ(c.nodes[2].source, "can1");
  EXPECT_TRUE(c.nodes[5].axis_configured);
  EXPECT_DOUBLE_EQ(c.nodes[5].axis[2], 1.0);  // normalised
  EXPECT_FALSE(c.nodes[4].axis_configured);
  EXPECT_NEAR(c.nodes[4].axis[2], std::cos(50.0 * M_PI / 180.0), 1e-12);
  EXPECT_EQ(c.socket.mode, 0640U);
  EXPECT_EQ(c.socket.tcp_port, 2947);
  EXPECT_EQ(c.socket.admin_groups, std::vector<std::string>{"wheel"});
  EXPECT_TRUE(c.recorder.enabled);
  EXPECT_EQ(c.recorder.frames_max_bytes, 1048576U);
  EXPECT_EQ(c.recorder.journal_path, "");
  EXPECT_EQ(c.user, "rimud");
  EXPECT_EQ(c.node_id_map().node_of(0x300), 2);
  EXPECT_EQ(c.geometry().sensor_count(), 6);
}

TEST(ConfigFile, SocketModeAsAString) {
  EXPECT_EQ(load_config_text("[socket]\nmode = \"0600\"\n", "t").socket.mode, 0600U);
}

bool same(const DaemonConfig& a, const DaemonConfig& b) {
  if (a.node_count != b.node_count || a.sample_rate_hz != b.sample_rate_hz || a.epoch_rate_hz != b.epoch_rate_hz ||
      a.latency_budget_us != b.latency_budget_us || a.stale_after_periods != b.stale_after_periods ||
      a.can_base_id != b.can_base_id || a.cone_half_angle_deg != b.cone_half_angle_deg ||
      a.sigma_mps2 != b.sigma_mps2 || a.user != b.user) {
    return false;
  }
  const auto& f = a.fdi;
  const auto& g = b.fdi;
  if (f.detector != g.detector || f.epsa.method != g.epsa.method ||
      f.epsa.false_alarm_probability != g.epsa.false_alarm_probability ||
      f.epsa.dsd_threshold_sigma != g.epsa.dsd_threshold_sigma || f.persistence_k != g.persistence_k ||
      f.persistence_n != g.persistence_n || f.flat_line_epochs != g.flat_line_epochs ||
      f.sequential.false_detection_per_epoch != g.sequential.false_detection_per_epoch ||
      f.sequential.consistency_probability != g.sequential.consistency_probability ||
      f.sequential.decision_margin != g.sequential.decision_margin ||
      f.sequential.pair_penalty != g.sequential.pair_penalty || f.estimate_noise_online != g.estimate_noise_online ||
      f.bias_time_constant_epochs != g.bias_time_constant_epochs || f.bias_limit_mps2 != g.bias_limit_mps2) {
    return false;
  }
  if (a.sources.size() != b.sources.size() || a.nodes.size() != b.nodes.size()) return false;
  for (std::size_t i = 0; i < a.sources.size(); ++i) {
    const auto& s = a.sources[i];
    const auto& t = b.sources[i];
    if (s.name != t.name || s.kind != t.kind || s.interface != t.interface || s.port != t.port || s.baud != t.baud ||
        s.bitrate_bps != t.bitrate_bps || s.nodes != t.nodes) {
      return false;
    }
  }
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    const auto& n = a.nodes[i];
    const auto& m = b.nodes[i];
    if (n.id != m.id || n.can_id != m.can_id || n.axis != m.axis || n.sigma_mps2 != m.sigma_mps2 ||
        n.source != m.source) {
      return false;
    }
  }
  const auto& s = a.socket;
  const auto& t = b.socket;
  if (s.enabled != t.enabled || s.path != t.path || s.mode != t.mode || s.group != t.group ||
      s.tcp_port != t.tcp_port || s.admin_groups != t.admin_groups || s.max_clients != t.max_clients ||
      s.max_clients_per_user != t.max_clients_per_user || s.admin_reserve != t.admin_reserve ||
      s.idle_timeout_s != t.idle_timeout_s) {
    return false;
  }
  const auto& r = a.recorder;
  const auto& q = b.recorder;
  return r.enabled == q.enabled && r.frames_path == q.frames_path && r.frames_max_bytes == q.frames_max_bytes &&
         r.frames_keep == q.frames_keep && r.journal_path == q.journal_path &&
         r.flush_interval_ms == q.flush_interval_ms;
}

TEST(ConfigRender, EffectiveConfigLoadsBackTheSame) {
  for (const char* text : {"", kFullConfig}) {
    const DaemonConfig c = load_config_text(text, "in.toml");
    const std::string printed = effective_config_toml(c);
    SCOPED_TRACE(printed);
    const DaemonConfig again = load_config_text(printed, "printed.toml");
    EXPECT_TRUE(same(c, again));
    EXPECT_NE(printed.find("base_id = 0x"), std::string::npos);
  }
}

TEST(ConfigRender, ConfigObject) {
  const nlohmann::json j = config_object(load_config_text(kFullConfig, "full.toml"));
  EXPECT_EQ(j["class"], "CONFIG");
  EXPECT_EQ(j["origin"], "full.toml");
  EXPECT_EQ(j["imu"]["node_count"], 6);
  EXPECT_EQ(j["node"].size(), 6U);
  EXPECT_EQ(j["node"][1]["can_id"], 0x300);
  EXPECT_EQ(j["node"][5]["axis_from"], "configured");
  EXPECT_EQ(j["node"][4]["axis_from"], "cone");
  EXPECT_EQ(j["source"][1]["kind"], "slcan");
  EXPECT_EQ(j["socket"]["mode"], "0640");
  EXPECT_EQ(j["fdi"]["detector"], "modified-epsa");
}

// --- every error path, each naming key and line ---------------------------------------

TEST(ConfigErrors, SyntaxErrorNamesTheLine) {
  const ConfigProblem p = only_problem("[imu]\nnode_count = 7\nsample_rate_hz = = 3\n");
  EXPECT_EQ(p.line, 3U) << p.to_string();
}

TEST(ConfigErrors, DuplicateTomlKeyIsASyntaxError) {
  const ConfigProblem p = only_problem("[imu]\nnode_count = 7\nnode_count = 6\n");
  EXPECT_EQ(p.line, 3U) << p.to_string();
}

TEST(ConfigErrors, UnknownKeys) {
  expect_problem("colour = 3\n", 1, "colour", "unknown key");
  expect_problem("[imu]\nnode_count = 7\nsample_rate = 100\n", 3, "imu.sample_rate", "unknown key");
  expect_problem("[fdi]\n\nmethd = \"epsa\"\n", 3, "fdi.methd", "unknown key");
  expect_problem("[[node]]\nid = 1\ngain = 2\n", 3, "node[0].gain", "unknown key");
  expect_problem("[[source]]\ninterface = \"can0\"\n[[source]]\ninterface = \"can1\"\nspeed = 5\nnodes=[1]\n", 5,
                 "source[1].speed", "unknown key");
  expect_problem("[socket]\nowner = \"x\"\n", 2, "socket.owner", "unknown key");
  expect_problem("[recorder]\nrotate = true\n", 2, "recorder.rotate", "unknown key");
}

TEST(ConfigErrors, WrongTypes) {
  expect_problem("[imu]\nsample_rate_hz = \"fast\"\n", 2, "imu.sample_rate_hz", "expected a number, got a string");
  expect_problem("[imu]\nnode_count = 7.0\n", 2, "imu.node_count", "expected an integer");
  expect_problem("imu = 3\n", 1, "imu", "expected a table");
  expect_problem("[source]\ninterface = \"can0\"\n", 1, "source", "expected an array of tables");
  expect_problem("[fdi]\nestimate_noise_online = 1\n", 2, "fdi.estimate_noise_online", "expected a boolean");
  expect_problem("[fdi]\ndetector = 2\n", 2, "fdi.detector", "expected a string");
  expect_problem("[socket]\nadmin_groups = \"wheel\"\n", 2, "socket.admin_groups", "expected an array of strings");
  expect_problem("[socket]\nadmin_groups = [\"wheel\", 3]\n", 2, "socket.admin_groups[1]", "expected a string");
  expect_problem("[socket]\nmode = true\n", 2, "socket.mode", "expected an octal integer");
  expect_problem("[[node]]\nid = 1\naxis = [1, 0]\n", 3, "node[0].axis", "three numbers");
  expect_problem("[[node]]\nid = 1\naxis = [1, 0, \"z\"]\n", 3, "node[0].axis", "three numbers");
  expect_problem("[[source]]\ninterface = \"can0\"\nnodes = 3\n", 3, "source[0].nodes", "expected an array");
}

TEST(ConfigErrors, OutOfRange) {
  expect_problem("[imu]\nnode_count = 3\n", 2, "imu.node_count", "out of range [4, 16]");
  expect_problem("[imu]\nnode_count = 17\n", 2, "imu.node_count", "out of range");
  expect_problem("[imu]\nsample_rate_hz = 5000\n", 2, "imu.sample_rate_hz", "out of range");
  expect_problem("[imu]\nsample_rate_hz = -1.0\n", 2, "imu.sample_rate_hz", "out of range");
  expect_problem("[imu]\nsample_rate_hz = nan\n", 2, "imu.sample_rate_hz", "out of range");
  expect_problem("[alignment]\nlatency_budget_us = -5\n", 2, "alignment.latency_budget_us", "out of range");
  expect_problem("[imu]\nsample_rate_hz = 1000\n[alignment]\nlatency_budget_us = 500000\n", 4,
                 "alignment.latency_budget_us", "history");
  expect_problem("[can]\nbase_id = 0x800\n", 2, "can.base_id", "out of range");
  expect_problem("[can]\nbase_id = 0x7FC\n", 2, "can.base_id", "11-bit");
  expect_problem("[geometry]\ncone_half_angle_deg = 0\n", 2, "geometry.cone_half_angle_deg", "out of range");
  // In range, but the cone's axes then lie in one plane: Geometry's refusal, at the setting.
  expect_problem("[geometry]\ncone_half_angle_deg = 90\n", 2, "geometry.cone_half_angle_deg", "rank-deficient");
  expect_problem("[noise]\nsigma_mps2 = 0\n", 2, "noise.sigma_mps2", "out of range");
  expect_problem("[fdi]\nfalse_alarm_probability = 1.5\n", 2, "fdi.false_alarm_probability", "out of range");
  expect_problem("[fdi]\nbias_time_constant_epochs = -1\n", 2, "fdi.bias_time_constant_epochs", "out of range");
  expect_problem("[fdi]\nbias_limit_mps2 = 0\n", 2, "fdi.bias_limit_mps2", "out of range");
  expect_problem("[fdi]\npersistence_k = 6\npersistence_n = 5\n", 2, "fdi.persistence_k", "above");
  expect_problem("[[node]]\nid = 8\n", 2, "node[0].id", "out of range [1, 7]");
  expect_problem("[[node]]\nid = 1\ncan_id = 0x800\n", 3, "node[0].can_id", "out of range");
  expect_problem("[[node]]\nid = 1\nsigma_mps2 = -0.1\n", 3, "node[0].sigma_mps2", "out of range");
  expect_problem("[[node]]\nid = 1\naxis = [0, 0, 0]\n", 3, "node[0].axis", "not a usable direction");
  expect_problem("[socket]\nmode = 0o1777\n", 2, "socket.mode", "permission mode");
  expect_problem("[socket]\ntcp_port = 70000\n", 2, "socket.tcp_port", "out of range");
  expect_problem("[socket]\npath = \"\"\n", 2, "socket.path", "Unix socket path");
  expect_problem("[recorder]\nflush_interval_ms = 5000\n", 2, "recorder.flush_interval_ms", "out of range");
  expect_problem("[recorder]\nframes_max_bytes = 10\n", 2, "recorder.frames_max_bytes", "out of range");
  expect_problem("[recorder]\nenabled = true\nframes_path = \"\"\njournal_path = \"\"\n", 1, "recorder", "both empty");
}

TEST(ConfigErrors, DuplicateNodes) {
  expect_problem("[[node]]\nid = 3\n\n[[node]]\nid = 3\n", 5, "node[1].id", "duplicate node 3");
  expect_problem("[[node]]\nid = 3\ncan_id = 0x101\n", 3, "node[0].can_id", "both use CAN id");
  expect_problem(
      "[[source]]\ninterface = \"can0\"\nnodes = [1, 2, 3, 4]\n[[source]]\ninterface = \"can1\"\nnodes = [4, 5, 6, "
      "7]\n",
      6, "source[1].nodes", "node 4 is already carried by source 'can0'");
  expect_problem("[[source]]\ninterface = \"can0\"\nnodes = [1, 1]\n", 3, "source[0].nodes[1]", "listed twice");
}

TEST(ConfigErrors, BadSources) {
  expect_problem("[[source]]\nkind = \"usb\"\n", 2, "source[0].kind", "not a source kind");
  expect_problem("[[source]]\nkind = \"slcan\"\n", 1, "source[0].port", "needs its serial port");
  expect_problem("[[source]]\nkind = \"socketcan\"\n", 1, "source[0].interface", "needs its interface");
  expect_problem("[[source]]\ninterface = \"can0\"\nport = \"/dev/ttyS0\"\n", 3, "source[0].port", "slcan");
  expect_problem("[[source]]\nkind = \"slcan\"\nport = \"/dev/ttyUSB0\"\nbitrate = 333333\n", 4, "source[0].bitrate",
                 "no slcan code");
  expect_problem("[[source]]\ninterface = \"a very long interface\"\n", 2, "source[0].interface",
                 "not a network interface name");
  expect_problem("[[source]]\nname = \"two words\"\ninterface = \"can0\"\n", 2, "source[0].name", "not usable");
  expect_problem(
      "[[source]]\ninterface = \"can0\"\nnodes = [1,2,3]\n[[source]]\ninterface = \"can0\"\nnodes = [4,5,6,7]\n", 4,
      "source[1].name", "used twice");
  expect_problem("[[source]]\ninterface = \"can0\"\nnodes = [1,2,3]\n[[source]]\ninterface = \"can1\"\n", 4,
                 "source[1].nodes", "each must list");
  expect_problem("[[source]]\ninterface = \"can0\"\nnodes = [1,2,3]\n", 1, "source",
                 "nodes 4, 5, 6, 7 carried by no source");
  expect_problem("[[source]]\nkind = \"virtual\"\n", 1, "source[0].path", "needs the FIFO");
  expect_problem("[[source]]\nkind = \"virtual\"\npath = \"/tmp/f\"\nport = \"/dev/x\"\n", 4, "source[0].port",
                 "not for kind");
  expect_problem("[[source]]\ninterface = \"can0\"\npath = \"/tmp/f\"\n", 3, "source[0].path", "virtual");
  expect_problem("[fdi]\ndetector = \"magic\"\n", 2, "fdi.detector", "not a detector");
  // fdi.method was parsed and then overwritten by fdi.detector; now refused, naming what to set.
  expect_problem("[fdi]\nmethod = \"epsa\"\n", 2, "fdi.method", "removed: the parity method follows fdi.detector");
  expect_problem("[fdi]\nmethod = \"psa\"\n", 2, "fdi.method", "set fdi.detector instead");
}

TEST(ConfigErrors, DegenerateAxesNameTheNode) {
  // Seven axes in one plane cannot observe three components.
  std::string text;
  for (int k = 1; k <= 7; ++k) {
    text += "[[node]]\nid = " + std::to_string(k) + "\naxis = [" + std::to_string(std::cos(k)) + ", " +
            std::to_string(std::sin(k)) + ", 0]\n";
  }
  const ConfigProblem p = only_problem(text);
  EXPECT_EQ(p.key, "node[0].axis");
  EXPECT_EQ(p.line, 3U);
}

TEST(ConfigErrors, FlatConeStillChecksTheNodes) {
  try {
    (void)load_config_text("[geometry]\ncone_half_angle_deg = 90\n[[node]]\nid = 3\ncan_id = 0x101\n", "t.toml");
    FAIL();
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 2U) << e.what();
    const std::string all = e.what();
    EXPECT_NE(all.find("t.toml:2: geometry.cone_half_angle_deg: geometry: the 7 axes are rank-deficient"),
              std::string::npos)
        << all;
    EXPECT_NE(all.find("t.toml:5: node[0].can_id: node 3 and node 1 both use CAN id 257"), std::string::npos) << all;
  }
}

TEST(ConfigErrors, AllProblemsAreReported) {
  try {
    (void)load_config_text("[imu]\nnode_count = 2\nsample_rate_hz = \"x\"\nextra = 1\n", "t.toml");
    FAIL();
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 3U);
    const std::string all = e.what();
    EXPECT_NE(all.find("t.toml:2: imu.node_count"), std::string::npos) << all;
    EXPECT_NE(all.find("t.toml:3: imu.sample_rate_hz"), std::string::npos) << all;
    EXPECT_NE(all.find("t.toml:4: imu.extra"), std::string::npos) << all;
  }
}

TEST(ConfigErrors, MissingFile) {
  try {
    (void)load_config_file("/nonexistent/rimud.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rimud.toml: cannot open"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rimu::daemon
