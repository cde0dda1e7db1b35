// The rimud binary: --check-config, exit statuses, the replay's JSON Lines, malformed log
// lines, the journal replay, and a replay serving the health socket.

#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "daemon/config/config_loader.hpp"
#include "health_shape.hpp"
#include "rimud_process.hpp"

namespace {

using nlohmann::json;
using rimu::test::parse_json_lines;
using rimu::test::run_process;

const std::string kRimud = RIMUD_BINARY;
const std::string kSample = RIMUD_SAMPLE_LOG;

class RimudCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = rimu::test::make_temp_dir("rimud-cli"); }
  void TearDown() override { (void)std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string write(const std::string& name, const std::string& text) const {
    rimu::test::write_file(path(name), text);
    return path(name);
  }
  std::string dir_;
};

// The first `count` lines of the sample log.
std::string sample_log_lines(std::size_t count) {
  std::ifstream in(kSample);
  std::string line;
  std::string out;
  for (std::size_t i = 0; i < count && std::getline(in, line); ++i) out += line + "\n";
  return out;
}

TEST_F(RimudCli, CheckConfigPrintsTheEffectiveConfiguration) {
  const std::string cfg = write("ok.toml", "[imu]\nsample_rate_hz = 200\n[[node]]\nid = 2\nsigma_mps2 = 0.03\n");
  const auto r = run_process({kRimud, "--check-config", cfg});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  // What it prints is a configuration that loads to the same values.
  const rimu::daemon::DaemonConfig printed = rimu::daemon::load_config_text(r.out, "printed");
  EXPECT_DOUBLE_EQ(printed.sample_rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(printed.nodes[1].sigma_mps2, 0.03);
  EXPECT_EQ(printed.nodes.size(), 7U);
  EXPECT_NE(r.out.find("latency_budget_us = 20000"), std::string::npos) << r.out;
}

TEST_F(RimudCli, BadConfigurationExits78NamingKeyAndLine) {
  const std::string cfg = write("bad.toml", "[imu]\nnode_count = 7\ncolour = \"red\"\n[fdi]\npersistence_k = \"3\"\n");
  for (const std::vector<std::string>& argv : {std::vector<std::string>{kRimud, "--check-config", cfg},
                                               std::vector<std::string>{kRimud, "--replay", kSample, "--config", cfg},
                                               std::vector<std::string>{kRimud, "--config", cfg}}) {
    const auto r = run_process(argv);
    EXPECT_EQ(r.exit_status, 78) << argv[1] << ": " << r.err;
    EXPECT_NE(r.err.find(cfg + ":3: imu.colour: unknown key"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(cfg + ":5: fdi.persistence_k: expected an integer, got a string"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  const auto missing = run_process({kRimud, "--check-config", path("absent.toml")});
  EXPECT_EQ(missing.exit_status, 78);
  EXPECT_NE(missing.err.find("absent.toml: cannot open"), std::string::npos) << missing.err;
}

TEST_F(RimudCli, UsageErrorsExit64) {
  EXPECT_EQ(run_process({kRimud, "--replay", kSample, "--speed", "fast"}).exit_status, 64);
  EXPECT_EQ(run_process({kRimud, "--replay", kSample, "--speed", "-2"}).exit_status, 64);
  EXPECT_EQ(run_process({kRimud, "--speed", "2"}).exit_status, 64);  // --speed needs --replay
  EXPECT_EQ(run_process({kRimud, "--no-such-option"}).exit_status, 64);
  EXPECT_EQ(run_process({kRimud, "--check-config", "a.toml", "--replay", kSample}).exit_status, 64);
  const auto help = run_process({kRimud, "--help"});
  EXPECT_EQ(help.exit_status, 0);
  EXPECT_NE(help.out.find("--replay"), std::string::npos);
}

TEST_F(RimudCli, ReplayOfAMissingLogExits66) {
  const auto r = run_process({kRimud, "--replay", path("nothing.log"), "--speed", "max"});
  EXPECT_EQ(r.exit_status, 66);
  EXPECT_NE(r.err.find("nothing.log"), std::string::npos) << r.err;
}

TEST_F(RimudCli, ReplayWritesHealthLinesEndingWithTheFinalState) {
  const auto r = run_process({kRimud, "--replay", kSample, "--speed", "max"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const std::vector<json> lines = parse_json_lines(r.out);
  ASSERT_GE(lines.size(), 3U);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    rimu::test::expect_health_shape(lines[i], 7, "line " + std::to_string(i + 1));
  }
  // The first line is the first epoch; a change follows (the fault); the last is final.
  EXPECT_EQ(lines.front()["epoch"], 1);
  const json& last = lines.back();
  EXPECT_EQ(last["sensors"][2]["state"], "faulty");
  EXPECT_EQ(last["sensors"][2]["reason"], "parity_single");
  EXPECT_EQ(last["sensors"][0]["state"], "ok");
  EXPECT_EQ(last["fault"]["isolations"], 1);
  EXPECT_TRUE(last["specific_force"].is_array());
  EXPECT_NE(r.err.find(std::to_string(last["epoch"].get<int>()) + " epochs"), std::string::npos) << r.err;
  // Deterministic: the log's own timestamps are the time.
  const auto again = run_process({kRimud, "--replay", kSample, "--speed", "max"});
  EXPECT_EQ(again.out, r.out);
}

TEST_F(RimudCli, MalformedLogLinesAreCountedAndReportedNeverFatal) {
  std::string log = sample_log_lines(700);
  std::istringstream in(log);
  std::string mixed;
  std::string line;
  int n = 0;
  std::vector<int> bad_lines;
  while (std::getline(in, line)) {
    mixed += line + "\n";
    ++n;
    if (n == 100) {
      mixed += "this is not a candump line\n";
      bad_lines.push_back(++n);
    } else if (n == 300) {
      mixed += "(1700000003.5) can0 101#0011223344556677\n";  // 1 decimal: not candump's
      bad_lines.push_back(++n);
    } else if (n == 400) {
      mixed += "(1700000004.000000) can0 1G1#00\n";
      bad_lines.push_back(++n);
    } else if (n == 500) {
      mixed += std::string(5000, 'x') + "\n";  // longer than any line the reader keeps
      bad_lines.push_back(++n);
      mixed += "# a comment\n\nDROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)\n";
      n += 3;
    }
  }
  const std::string path_log = write("mixed.log", mixed);
  const auto r = run_process({kRimud, "--replay", path_log, "--speed", "max"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.err.find("4 malformed lines"), std::string::npos) << r.err;
  for (int b : bad_lines) {
    EXPECT_NE(r.err.find("mixed.log:" + std::to_string(b) + ":"), std::string::npos) << "line " << b << "\n" << r.err;
  }
  const std::vector<json> lines = parse_json_lines(r.out);
  ASSERT_FALSE(lines.empty());
  for (const json& h : lines) rimu::test::expect_health_shape(h, 7, "mixed");
  EXPECT_GT(lines.back()["epoch"].get<int>(), 90);  // 700 frames of 7 nodes at 100 Hz
}

TEST_F(RimudCli, EmptyLogGivesOneFinalLineWithNothingKnown) {
  const std::string empty = write("empty.log", "# nothing recorded\n");
  const auto r = run_process({kRimud, "--replay", empty, "--speed", "max"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const std::vector<json> lines = parse_json_lines(r.out);
  ASSERT_EQ(lines.size(), 1U);
  rimu::test::expect_health_shape(lines[0], 7, "empty");
  EXPECT_EQ(lines[0]["epoch"], 0);
  EXPECT_EQ(lines[0]["sensors"][0]["state"], "settling");
  EXPECT_EQ(lines[0]["sensors"][0]["reason"], "not_judged");
}

TEST_F(RimudCli, AFileWithoutACandumpLineExits65SayingWhatItLooksLike) {
  // A binary capture (a pcap header and records), and Vector ASC: neither is a candump log.
  const std::string binary = write("capture.pcap", std::string("\xd4\xc3\xb2\xa1\x02\x00\x04\x00\n\x01\x00\n", 12));
  auto r = run_process({kRimud, "--replay", binary, "--speed", "max"});
  EXPECT_EQ(r.exit_status, 65) << r.err;
  EXPECT_NE(r.err.find("no candump log line in 2 lines: it looks like binary data"), std::string::npos) << r.err;
  const std::string asc = write("drive.asc",
                                "date Sam Sep 30 15:06:13.191 2017\nbase hex  timestamps absolute\n"
                                "   1.015991 1  101             Rx   d 8 01 02 03 04 05 06 07 08\n");
  r = run_process({kRimud, "--replay", asc, "--speed", "max"});
  EXPECT_EQ(r.exit_status, 65) << r.err;
  EXPECT_NE(r.err.find("a Vector ASC log"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("asc2log"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("drive.asc:1: "), std::string::npos) << r.err;
  // One frame among the junk is a log with malformed lines, not an unreadable file.
  const std::string mixed = write("mixed.log", "junk\n(1700000000.000000) can0 3A0#00\n");
  r = run_process({kRimud, "--replay", mixed, "--speed", "max"});
  EXPECT_EQ(r.exit_status, 0) << r.err;
  EXPECT_NE(r.err.find("1 malformed lines, 1 frames ignored (1 with no node's ID)"), std::string::npos) << r.err;
}

TEST_F(RimudCli, EpochCsvHasARowPerEpoch) {
  const std::string csv = path("epochs.csv");
  const auto r = run_process({kRimud, "--replay", kSample, "--speed", "max", "--epoch-csv", csv});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  std::istringstream in(rimu::test::read_file(csv));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("# rimud epoch CSV", 0), 0U) << line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("t_s,epoch,in_use,parity_d,parity_threshold,sequential_evidence,s1_state,", 0), 0U) << line;
  std::size_t rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_NE(r.err.find(" " + std::to_string(rows) + " epochs"), std::string::npos) << r.err;
  // An unwritable path is refused before the replay starts; a journal has no epochs.
  const auto bad = run_process({kRimud, "--replay", kSample, "--epoch-csv", path("no/such/dir/e.csv")});
  EXPECT_EQ(bad.exit_status, 73) << bad.err;
  EXPECT_NE(bad.err.find("no/such/dir/e.csv"), std::string::npos) << bad.err;
  const std::string journal = write("health.jsonl", "{\"class\":\"HEALTH\",\"time\":\"2026-01-01T00:00:00Z\"}\n");
  const auto from_journal = run_process({kRimud, "--replay", journal, "--epoch-csv", csv});
  EXPECT_EQ(from_journal.exit_status, 64) << from_journal.err;
}

TEST_F(RimudCli, ReplayUsesTheConfiguredNodes) {
  // A configuration that puts node 3 on another identifier: the sample's 0x103 frames are
  // then unknown and node 3 ends stale instead of faulty.
  const std::string cfg = write("moved.toml", "[[node]]\nid = 3\ncan_id = 0x203\n");
  const auto r = run_process({kRimud, "--replay", kSample, "--speed", "max", "--config", cfg});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const std::vector<json> lines = parse_json_lines(r.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back()["sensors"][2]["state"], "stale");
}

TEST_F(RimudCli, JournalReplayPlaysTheTimelineBack) {
  const auto first = run_process({kRimud, "--replay", kSample, "--speed", "max"});
  ASSERT_EQ(first.exit_status, 0);
  const std::string journal = write("health.jsonl", first.out + "not json\n{\"class\":\"STATS\"}\n");
  const auto r = run_process({kRimud, "--replay", journal, "--speed", "max"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(r.out, first.out);
  EXPECT_NE(r.err.find("2 malformed lines"), std::string::npos) << r.err;
  const std::size_t n = parse_json_lines(first.out).size();
  EXPECT_NE(r.err.find("health.jsonl:" + std::to_string(n + 1) + ": not a JSON object"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("health.jsonl:" + std::to_string(n + 2) + ": not a HEALTH object"), std::string::npos) << r.err;
}

TEST_F(RimudCli, ReplayServesTheHealthSocket) {
  const std::string sock = path("rimud.sock");
  // 12 s of log at 6x; --hold keeps the socket up after the end until SIGTERM, so a slow
  // machine cannot make the client miss it.
  rimu::test::RunningProcess replay({kRimud, "--replay", kSample, "--speed", "6", "--socket", sock, "--hold"});
  rimu::test::LineClient client(sock, 5000);
  ASSERT_TRUE(client.connected()) << replay.err();
  const json version = json::parse(client.read_line(2000));
  EXPECT_EQ(version["class"], "VERSION");
  EXPECT_EQ(version["proto_major"], 1);
  client.send("?WATCH={\"enable\":true};\n");
  bool saw_fault = false;
  for (int i = 0; i < 50 && !saw_fault; ++i) {
    const std::string line = client.read_line(3000);
    if (line.empty()) break;
    const json j = json::parse(line);
    if (j["class"] == "HEALTH") {
      rimu::test::expect_health_shape(j, 7, "pushed");
      saw_fault = j["sensors"][2]["state"] == "faulty";
    }
  }
  EXPECT_TRUE(saw_fault) << "the isolation at 4 s was not pushed to the watcher";
  client.send("?STATS;\n");
  json stats;
  for (int i = 0; i < 50; ++i) {
    const std::string line = client.read_line(2000);
    if (line.empty()) break;
    stats = json::parse(line);
    if (stats["class"] == "STATS") break;
  }
  ASSERT_EQ(stats["class"], "STATS");
  EXPECT_GT(stats["replay"]["frames"].get<int>(), 0);
  EXPECT_EQ(stats["replay"]["ignored_frames"]["total"], 0);  // the sample holds only the nodes' frames
  EXPECT_EQ(stats["nodes"].size(), 7U);
  EXPECT_TRUE(stats["nodes"][0]["clock"]["drift_ppm"].is_number());
  EXPECT_TRUE(stats["latency"]["alignment_wait"]["p99_us"].is_number());
  // Held after the log ends (the summary is written at the end), until SIGTERM.
  ASSERT_TRUE(replay.stderr_shows("rimud: replayed", 0, std::chrono::seconds(30)))
      << "the replay's summary did not come\n"
      << replay.err();
  EXPECT_EQ(replay.wait(300), -1) << "a held replay must not exit on its own";
  client.send("?HEALTH;\n");
  json held = json::object();
  for (int i = 0; i < 50 && held.value("class", "") != "HEALTH"; ++i) {
    const std::string line = client.read_line(2000);
    if (line.empty()) break;
    held = json::parse(line);
  }
  EXPECT_EQ(held.value("class", ""), "HEALTH");
  replay.signal(SIGTERM);
  EXPECT_EQ(replay.wait(20000), 0) << replay.err();
  EXPECT_NE(access(sock.c_str(), F_OK), 0) << "the socket file is removed at the end";
  const std::vector<json> lines = parse_json_lines(replay.out());
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back()["sensors"][2]["state"], "faulty");
}

}  // namespace
