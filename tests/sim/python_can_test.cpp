// The logs rimu-sim writes read back identically through the project's candump reader and
// through python-can's CanutilsLogReader (Debian's python3-can, from scripts/install-deps.sh;
// without it the test fails rather than being skipped).
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "drivers/transport/bus_state.hpp"
#include "replay/candump/candump_line.hpp"
#include "replay/candump/candump_reader.hpp"
#include "tools/sim/recorder.hpp"
#include "tools/sim/scenario_file.hpp"
#include "tools/sim/simulation.hpp"
#include "sim_test_support.hpp"

namespace rimu::sim {
namespace {

struct CommandResult {
  int status = -1;
  std::string out;
};

CommandResult run_shell(const std::string& command) {
  CommandResult r;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen((command + " 2>&1").c_str(), "r"), ::pclose);
  if (!pipe) return r;
  std::array<char, 65536> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe.get())) > 0) r.out.append(buf.data(), n);
  r.status = ::pclose(pipe.release());
  return r;
}

std::string hex(const drivers::CanFrame& f) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string s;
  if (f.remote) return s;
  for (std::size_t i = 0; i < f.length; ++i) {
    s += kHex[f.data[i] >> 4U];
    s += kHex[f.data[i] & 0xFU];
  }
  return s;
}

// Our reader's frames in the script's format. python-can knows an error frame only by its
// CAN_ERR_BUSERROR bit; any other error frame it reads as an extended frame whose identifier is
// the error class (CAN_ERR_FLAG dropped). That is python-can's view, so it is ours here too.
std::string as_python_can_prints(const std::string& log_path) {
  replay::CandumpReader reader(log_path);
  replay::CandumpRecord r;
  std::string out;
  char line[256];
  while (reader.next(r)) {
    const drivers::CanFrame& f = r.frame;
    const std::string time = std::to_string(r.time_ns / 1'000'000'000) + "." + [&] {
      char us[8];
      std::snprintf(us, sizeof us, "%06lld", static_cast<long long>(r.time_ns % 1'000'000'000 / 1000));
      return std::string(us);
    }();
    if (f.error && (f.id & drivers::can_error::kBusError)) {
      out += time + " ERROR\n";
      continue;
    }
    const bool extended = f.extended || f.error;
    std::snprintf(line, sizeof line, "%s %s %X %d %d %d %d %d %s\n", time.c_str(), std::string(r.interface).c_str(),
                  f.id, extended ? 1 : 0, f.remote ? 1 : 0, f.fd ? 1 : 0, (f.fd_flags & 1U) ? 1 : 0, f.length,
                  hex(f).c_str());
    out += line;
  }
  EXPECT_EQ(reader.counts().invalid, 0U) << reader.problem_report();
  return out;
}

void expect_same_reading(const std::string& scenario_name, const std::string& interface_override = "") {
  Scenario s = load_scenario(std::string(RIMU_SCENARIO_DIR) + "/" + scenario_name + ".toml");
  if (!interface_override.empty()) s.interface = interface_override;
  Simulation sim(s, s.seed.value_or(1));
  std::ostringstream log;
  replay::CandumpWriter writer(log);
  RecorderSinks sinks;
  sinks.candump = &writer;
  record(sim, sinks);
  const std::string path = testing::temp_path("pycan_" + scenario_name + ".log");
  testing::write_file(path, log.str());

  const CommandResult py = run_shell(std::string(RIMU_DEBIAN_PYTHON) + " " + RIMU_PRINT_SCRIPT + " " + path);
  ASSERT_EQ(py.status, 0) << "python3-can missing? " << py.out.substr(0, 2000);
  const std::string ours = as_python_can_prints(path);
  ASSERT_FALSE(ours.empty());
  // Line by line, so a difference shows where it is.
  std::istringstream a(py.out);
  std::istringstream b(ours);
  std::string la;
  std::string lb;
  std::size_t n = 0;
  while (true) {
    const bool more_a = static_cast<bool>(std::getline(a, la));
    const bool more_b = static_cast<bool>(std::getline(b, lb));
    ASSERT_EQ(more_a, more_b) << "line counts differ after " << n << " lines";
    if (!more_a) break;
    ++n;
    ASSERT_EQ(la, lb) << "frame " << n;
  }
  EXPECT_EQ(n, sim.counts().frames);
  std::remove(path.c_str());
}

TEST(SimPythonCan, ReadsTheJunkTrafficScenarioAsWeDo) {
  // Every kind of frame: samples, error frames (bus error and others), extended, RTR, CAN FD.
  expect_same_reading("junk_traffic");
}

TEST(SimPythonCan, ReadsAFaultScenarioOnAnotherInterfaceAsWeDo) {
  expect_same_reading("double_124_opposite_sign", "vcan1");
}

TEST(SimPythonCan, ReadsABusOffScenarioAsWeDo) { expect_same_reading("bus_off_recovers"); }

}  // namespace
}  // namespace rimu::sim
