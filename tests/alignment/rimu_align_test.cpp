// rimu-align on a candump log written by a fixture from the simulated nodes: the binary as a
// shell runs it, and the same code in process.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/transport/sample_codec.hpp"
#include "tools/align/epoch_line.hpp"
#include "tools/align/log_alignment.hpp"
#include "replay/candump/candump_writer.hpp"
#include "tests/alignment/simulated_nodes.hpp"

namespace rimu::align {
namespace {

constexpr std::int64_t kRecordingStart_ns = 1'700'000'000'000'000'000;
std::int64_t recording_at(double s) { return kRecordingStart_ns + static_cast<std::int64_t>(s * 1e9); }

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// CTest runs each test as its own process, in parallel: every file is named per process.
std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "rimu_align_" + std::to_string(::getpid()) + "_" + name;
}

RunResult run_binary(const std::string& args) {
  const std::string out = temp_path("stdout.txt");
  const std::string err = temp_path("stderr.txt");
  const std::string cmd = std::string(RIMU_ALIGN_BINARY) + " " + args + " >" + out + " 2>" + err;
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

// Six seconds of seven simulated nodes at 100 Hz as candump -l writes them, with node 3
// losing 5 samples and the lines a real log also holds.
class RimuAlignLog : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    bus_ = new test::SimulatedBus(test::SimulatedBus::random_nodes(7, 77), 100.0, {}, 99, kRecordingStart_ns);
    bus_->lose(3, recording_at(3.0), recording_at(3.05));
    path_ = temp_path("fixture.log");
    std::ofstream file(path_);
    file << "# recorded by the rimu-align test fixture\n";
    replay::CandumpWriter writer(file);
    const drivers::NodeIdMap map;
    bool wrote_extras = false;
    for (;;) {
      const test::SimulatedSample s = bus_->next();
      if (s.sample.host_time_ns > recording_at(6.0)) break;
      writer.write(s.sample.host_time_ns, "can0", drivers::encode_sample(s.sample, map));
      if (!wrote_extras && s.sample.host_time_ns > recording_at(1.0)) {
        wrote_extras = true;
        writer.write_dropcount(2, "can0", 2);
        file << "(1700000001.000000) can0 this-is-not-a-frame\n";
        drivers::CanFrame error;
        error.error = true;
        error.id = 0x004;
        error.length = 8;
        writer.write(s.sample.host_time_ns, "can0", error);
        drivers::CanFrame other;  // another device on the bus
        other.id = 0x321;
        other.length = 2;
        writer.write(s.sample.host_time_ns, "can0", other);
        writer.write(s.sample.host_time_ns, "can1", encode_sample(s.sample, map));  // another bus
      }
    }
  }
  static void TearDownTestSuite() {
    std::remove(path_.c_str());
    delete bus_;
    bus_ = nullptr;
  }

  static test::SimulatedBus* bus_;
  static std::string path_;
};

test::SimulatedBus* RimuAlignLog::bus_ = nullptr;
std::string RimuAlignLog::path_;

TEST_F(RimuAlignLog, PrintsOneLinePerEpochWithValuesAndStates) {
  const RunResult r = run_binary("--interface can0 " + path_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = lines_of(r.out);
  ASSERT_GT(lines.size(), 590U);
  EXPECT_EQ(lines[0].rfind("# rimu-align:", 0), 0U);
  double previous_s = 0.0;
  std::size_t checked = 0, missing3 = 0;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::istringstream in(lines[i]);
    std::string time_text;
    in >> time_text;
    const double t_s = std::stod(time_text);
    if (i > 1) {
      EXPECT_NEAR(t_s - previous_s, 0.01, 1e-6) << lines[i];
    }
    previous_s = t_s;
    // The line's 9 decimals are the epoch time exactly.
    const std::int64_t epoch_ns = std::stoll(time_text.substr(0, time_text.find('.'))) * 1'000'000'000 +
                                  std::stoll(time_text.substr(time_text.find('.') + 1));
    std::vector<std::string> values(7);
    for (auto& v : values) in >> v;
    std::string states;
    in >> states;
    ASSERT_EQ(states.size(), 7U) << lines[i];
    EXPECT_EQ(states.find_first_not_of("FMSI"), std::string::npos) << lines[i];
    if (states[2] == 'M' && epoch_ns > recording_at(2.99) && epoch_ns < recording_at(3.07)) ++missing3;
    for (int k = 0; k < 7; ++k) {
      const char state = states[static_cast<std::size_t>(k)];
      if (state == 'M' || state == 'S') {
        EXPECT_EQ(values[static_cast<std::size_t>(k)], "-") << lines[i];
      }
      if (state != 'F' || epoch_ns < recording_at(2.1)) continue;
      const double truth = bus_->true_value(k + 1, epoch_ns);
      // Interpolation bound with a 500 us timing error (node_clock_test's worst after 2 s is
      // ~405 us) and the log's 1 us timestamp resolution.
      const double h = 0.010001;
      const double bound =
          h * h / 8.0 * bus_->max_abs_second_derivative(k + 1) + 501e-6 * bus_->max_abs_derivative(k + 1) + 2e-6;
      EXPECT_NEAR(std::stod(values[static_cast<std::size_t>(k)]), truth, bound) << lines[i] << " node " << k + 1;
      ++checked;
    }
  }
  EXPECT_GT(checked, 2500U);
  EXPECT_GE(missing3, 4U);  // the 5 lost samples of node 3
  // stderr: the per-node counters and the bad line, named by file and line.
  EXPECT_NE(r.err.find("node samples lost"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\n3 "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(path_ + ":"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("other interfaces 1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("invalid lines 1"), std::string::npos) << r.err;
}

TEST_F(RimuAlignLog, TheBinaryAndTheLibraryGiveTheSameStream) {
  const RunResult r = run_binary("--interface can0 --no-summary " + path_);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  LogAlignmentOptions options;
  options.interface = "can0";
  LogAlignment alignment(options);
  replay::CandumpReader reader(path_);
  std::ostringstream out;
  const LogAlignmentResult result = alignment.run(reader, out);
  EXPECT_EQ(out.str(), r.out);
  EXPECT_EQ(result.epochs + 1, lines_of(r.out).size());
  EXPECT_EQ(result.frames.error_frames, 1U);
  EXPECT_EQ(result.frames.unknown_id, 1U);
  EXPECT_EQ(alignment.aligner().node_stats(3).lost, 5U);
}

TEST_F(RimuAlignLog, AFrameFromAnotherBusDuplicatesWhenInterfacesAreMixed) {
  // Without --interface the copy on can1 is the same sample again: dropped and counted.
  LogAlignment alignment(LogAlignmentOptions{});
  replay::CandumpReader reader(path_);
  std::ostringstream out;
  alignment.run(reader, out);
  std::uint64_t duplicates = 0;
  for (int k = 1; k <= 7; ++k) duplicates += alignment.aligner().node_stats(k).duplicates;
  EXPECT_EQ(duplicates, 1U);
}

TEST(RimuAlign, MissingLogIsAnErrorNamingTheFile) {
  const RunResult r = run_binary("/nonexistent/rimu.log");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("/nonexistent/rimu.log"), std::string::npos) << r.err;
}

TEST(RimuAlign, BadConfigurationIsAnErrorNamingTheKey) {
  const std::string path = temp_path("empty.log");
  std::ofstream(path) << "";
  const RunResult r = run_binary("--sample-rate 5000 " + path);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("sample_rate_hz"), std::string::npos) << r.err;
}

TEST(EpochLine, FormatsValuesMissingAndStates) {
  drivers::alignment::AlignedEpoch e;
  e.host_time_ns = 1'700'000'000'010'000'000;
  e.node_count = 3;
  e.nodes[0] = {drivers::alignment::NodeEpochState::kFresh, 0, true, -9.80665};
  e.nodes[1] = {drivers::alignment::NodeEpochState::kMissing, drivers::alignment::kEpochLate, false, 0.0};
  e.nodes[2] = {drivers::alignment::NodeEpochState::kInvalid, drivers::alignment::kEpochSaturated, true, 40.0};
  std::string line;
  append_epoch_line(line, e);
  EXPECT_EQ(line, "1700000000.010000000 -9.806650 - 40.000000 FMI\n");
}

}  // namespace
}  // namespace rimu::align
