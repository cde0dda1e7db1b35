// Cross-checks against the real tools: can-utils' log2asc reads what our writer writes, our
// reader reads what can-utils' asc2log writes, and python-can's CanutilsLogReader /
// CanutilsLogWriter agree with us. The tools come from scripts/install-deps.sh; a missing
// tool fails the test rather than skipping it.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "replay/candump/candump_reader.hpp"
#include "replay/candump/candump_writer.hpp"

namespace rimu::replay {
namespace {

struct CommandResult {
  int status = -1;
  std::string out;
};

CommandResult run(const std::string& command) {
  CommandResult r;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen((command + " 2>/dev/null").c_str(), "r"), ::pclose);
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe.get())) > 0) r.out.append(buf.data(), n);
  r.status = ::pclose(pipe.release());
  return r;
}

// An ASC line as white-space separated tokens; log2asc pads its columns.
std::vector<std::string> tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

using Tokens = std::vector<std::string>;

std::string temp_path(const std::string& name) { return ::testing::TempDir() + "rimu_candump_tools_" + name; }

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

CanFrame frame(std::uint32_t id, std::vector<std::uint8_t> data) {
  CanFrame f;
  f.id = id;
  f.length = static_cast<std::uint8_t>(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  return f;
}

// Frames of every kind that both sides represent.
std::vector<CanFrame> classic_mix() {
  std::vector<CanFrame> v;
  v.push_back(frame(0x101, {0x0A, 0x1B, 0x2C, 0x3D, 0x4E, 0x5F, 0x60, 0x01}));
  CanFrame ext = frame(0x12345678, {0xDE, 0xAD, 0xBE, 0xEF});
  ext.extended = true;
  v.push_back(ext);
  CanFrame rtr = frame(0x123, {});
  rtr.remote = true;
  rtr.length = 5;
  v.push_back(rtr);
  v.push_back(frame(0x7FF, {}));
  return v;
}

std::vector<CanFrame> read_log_text(const std::string& text, std::vector<std::int64_t>* times = nullptr,
                                    CandumpReadCounts* counts = nullptr) {
  std::istringstream in(text);
  CandumpReader reader(in);
  std::vector<CanFrame> out;
  CandumpRecord r;
  while (reader.next(r)) {
    out.push_back(r.frame);
    if (times) times->push_back(r.time_ns);
  }
  if (counts) *counts = reader.counts();
  return out;
}

TEST(CanUtils, Log2ascReadsWhatOurWriterWrites) {
  std::ostringstream log;
  CandumpWriter writer(log);
  const std::vector<CanFrame> frames = classic_mix();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    writer.write(1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 12'345'000, "can0", frames[i]);
  }
  CanFrame err = frame(0x40, {0, 0, 0, 0, 0, 0, 0, 0});
  err.error = true;
  writer.write(1'700'000'000'500'000'000, "can0", err);
  writer.write_dropcount(2, "can0", 2);
  writer.write(1'700'000'000'600'000'000, "can1", frames[0]);  // another interface: not converted
  const std::string path = temp_path("ours.log");
  write_file(path, log.str());

  const CommandResult r = run(std::string(RIMU_LOG2ASC) + " -I " + path + " can0");
  ASSERT_EQ(r.status, 0) << "log2asc failed on:\n" << log.str();
  std::vector<std::string> lines;
  std::istringstream asc(r.out);
  for (std::string line; std::getline(asc, line);) {
    if (!line.empty() && line[0] == ' ') lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 5U) << r.out;
  // <time> <channel> <id> Rx d <dlc> <bytes...> / r <dlc> / ErrorFrame
  EXPECT_EQ(tokens(lines[0]),
            (Tokens{"0.000000", "1", "101", "Rx", "d", "8", "0A", "1B", "2C", "3D", "4E", "5F", "60", "01"}));
  EXPECT_EQ(tokens(lines[1]), (Tokens{"0.012345", "1", "12345678x", "Rx", "d", "4", "DE", "AD", "BE", "EF"}));
  EXPECT_EQ(tokens(lines[2]), (Tokens{"0.024690", "1", "123", "Rx", "r", "5"}));
  EXPECT_EQ(tokens(lines[3]), (Tokens{"0.037035", "1", "7FF", "Rx", "d", "0"}));
  EXPECT_EQ(tokens(lines[4]), (Tokens{"0.500000", "1", "ErrorFrame"}));
  std::remove(path.c_str());
}

TEST(CanUtils, Log2ascReadsOurCanFdLines) {
  std::ostringstream log;
  CandumpWriter writer(log);
  CanFrame fd = frame(0x123, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88, 0x99, 0xAA, 0xBB, 0xCC});
  fd.fd = true;
  fd.fd_flags = 1;  // BRS
  writer.write(1'700'000'000'000'000'000, "can0", fd);
  const std::string path = temp_path("fd.log");
  write_file(path, log.str());
  const CommandResult r = run(std::string(RIMU_LOG2ASC) + " -I " + path + " can0");
  ASSERT_EQ(r.status, 0);
  // <time> CANFD <channel> Rx <id> <BRS> <ESI> <dlc> <length> <data...> <log2asc's constants>
  std::string line;
  for (std::istringstream asc(r.out); std::getline(asc, line);) {
    if (line.find("CANFD") != std::string::npos) break;
  }
  const Tokens t = tokens(line);
  ASSERT_GE(t.size(), 21U) << r.out;
  EXPECT_EQ(Tokens(t.begin(), t.begin() + 21),
            (Tokens{"0.000000", "CANFD", "1",  "Rx", "123", "1",  "0",  "9",  "12", "11", "22",
                    "33",       "44",    "55", "66", "77",  "88", "99", "AA", "BB", "CC"}));
  std::remove(path.c_str());
}

TEST(CanUtils, OurReaderReadsWhatAsc2logWrites) {
  // An ASC file as CANalyzer would write it, converted by the real asc2log.
  const std::string asc =
      "date Tue Nov 14 22:13:20.000 2023\n"
      "base hex  timestamps absolute\n"
      "internal events logged\n"
      "Begin Triggerblock Tue Nov 14 22:13:20.000 2023\n"
      "   0.000000 1  101             Rx   d 8 0A 1B 2C 3D 4E 5F 60 01\n"
      "   0.012345 1  12345678x       Rx   d 4 DE AD BE EF\n"
      "   0.020000 1  123             Rx   r 5\n"
      "   0.030000 1  7FF             Rx   d 0\n"
      "   0.040000 1  ErrorFrame\n"
      "   0.050000 CANFD   1 Rx        123                                   1 0 9 12 11 22 33 44 55 66 77 88 99 AA BB "
      "CC   130000  130     3000 0 0 0 0 0\n"
      "   0.060000 2  105             Rx   d 1 42\n"
      "End TriggerBlock\n";
  const std::string path = temp_path("in.asc");
  write_file(path, asc);
  const CommandResult r = run(std::string(RIMU_ASC2LOG) + " -I " + path);
  ASSERT_EQ(r.status, 0);

  std::vector<std::int64_t> times;
  CandumpReadCounts counts;
  const std::vector<CanFrame> got = read_log_text(r.out, &times, &counts);
  EXPECT_EQ(counts.invalid, 0U) << r.out;
  ASSERT_EQ(got.size(), 7U) << r.out;
  const std::vector<CanFrame> mix = classic_mix();
  for (std::size_t i = 0; i < mix.size(); ++i) EXPECT_EQ(got[i], mix[i]) << i << "\n" << r.out;
  EXPECT_TRUE(got[4].error);  // asc2log turns an ASC ErrorFrame into CAN_ERR_BUSERROR
  EXPECT_EQ(got[4].id, 0x80U);
  EXPECT_TRUE(got[5].fd);
  EXPECT_EQ(got[5].fd_flags, 1);
  EXPECT_EQ(got[5].length, 12);
  EXPECT_EQ(got[5].data[11], 0xCC);
  EXPECT_EQ(got[6], frame(0x105, {0x42}));
  // asc2log anchors the log at a date it may not parse; the spacing between frames survives.
  EXPECT_EQ(times[1] - times[0], 12'345'000);
  EXPECT_EQ(times[6] - times[0], 60'000'000);
  std::remove(path.c_str());
}

TEST(CanUtils, Log2ascThenAsc2logGivesOurFramesBack) {
  std::ostringstream log;
  CandumpWriter writer(log);
  const std::vector<CanFrame> frames = classic_mix();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    writer.write(1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 1'000'000, "can0", frames[i]);
  }
  const std::string log_path = temp_path("rt.log");
  const std::string asc_path = temp_path("rt.asc");
  write_file(log_path, log.str());
  ASSERT_EQ(run(std::string(RIMU_LOG2ASC) + " -I " + log_path + " -O " + asc_path + " can0").status, 0);
  const CommandResult r = run(std::string(RIMU_ASC2LOG) + " -I " + asc_path);
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(read_log_text(r.out), frames) << r.out;
  std::remove(log_path.c_str());
  std::remove(asc_path.c_str());
}

TEST(PythonCan, CanutilsLogReaderReadsWhatWeWrite) {
  std::ostringstream log;
  CandumpWriter writer(log);
  std::vector<CanFrame> frames = classic_mix();
  CanFrame fd = frame(0x123, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88, 0x99, 0xAA, 0xBB, 0xCC});
  fd.fd = true;
  fd.fd_flags = 3;
  frames.push_back(fd);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    writer.write(1'700'000'000'250'000'000 + static_cast<std::int64_t>(i) * 1'000'000, "vcan0", frames[i]);
  }
  const std::string path = temp_path("py.log");
  write_file(path, log.str());
  const std::string script =
      "import can\n"
      "for m in can.CanutilsLogReader('" +
      path +
      "'):\n"
      "    print('%.6f %s %X %d %d %d %d %d %s' % (m.timestamp, m.channel, m.arbitration_id, m.is_extended_id,"
      " m.is_remote_frame, m.is_fd, m.bitrate_switch, m.error_state_indicator, m.data.hex().upper()))\n";
  const std::string script_path = temp_path("read.py");
  write_file(script_path, script);
  const CommandResult r = run(std::string(RIMU_DEBIAN_PYTHON) + " " + script_path);
  ASSERT_EQ(r.status, 0) << "python3-can missing? " << r.out;
  EXPECT_EQ(r.out,
            "1700000000.250000 vcan0 101 0 0 0 0 0 0A1B2C3D4E5F6001\n"
            "1700000000.251000 vcan0 12345678 1 0 0 0 0 DEADBEEF\n"
            "1700000000.252000 vcan0 123 0 1 0 0 0 \n"
            "1700000000.253000 vcan0 7FF 0 0 0 0 0 \n"
            "1700000000.254000 vcan0 123 0 0 1 1 1 112233445566778899AABBCC\n");
  std::remove(path.c_str());
  std::remove(script_path.c_str());
}

TEST(PythonCan, WeReadWhatCanutilsLogWriterWrites) {
  const std::string path = temp_path("pywritten.log");
  const std::string script =
      "import can\n"
      "w = can.CanutilsLogWriter('" +
      path +
      "', channel='vcan0')\n"
      "w.on_message_received(can.Message(timestamp=1700000000.5, arbitration_id=0x101, data=bytes(range(8)),"
      " is_extended_id=False))\n"
      "w.on_message_received(can.Message(timestamp=1700000000.625, arbitration_id=0x1abcdef, data=b'\\x01',"
      " is_extended_id=True))\n"
      "w.on_message_received(can.Message(timestamp=1700000000.75, arbitration_id=0x123, is_remote_frame=True,"
      " is_extended_id=False))\n"
      "w.on_message_received(can.Message(timestamp=1700000000.875, arbitration_id=0x123, is_fd=True,"
      " bitrate_switch=True, data=bytes(12), is_extended_id=False))\n"
      "w.stop()\n";
  const std::string script_path = temp_path("write.py");
  write_file(script_path, script);
  ASSERT_EQ(run(std::string(RIMU_DEBIAN_PYTHON) + " " + script_path).status, 0);
  std::ifstream f(path);
  std::stringstream text;
  text << f.rdbuf();
  std::vector<std::int64_t> times;
  CandumpReadCounts counts;
  const std::vector<CanFrame> got = read_log_text(text.str(), &times, &counts);
  EXPECT_EQ(counts.invalid, 0U) << text.str();
  ASSERT_EQ(got.size(), 4U) << text.str();
  EXPECT_EQ(got[0], frame(0x101, {0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_TRUE(got[1].extended);
  EXPECT_EQ(got[1].id, 0x1ABCDEFU);
  EXPECT_TRUE(got[2].remote);
  EXPECT_TRUE(got[3].fd);
  EXPECT_EQ(got[3].fd_flags, 1);
  EXPECT_EQ(got[3].length, 12);
  EXPECT_EQ(times[0], 1'700'000'000'500'000'000);
  EXPECT_EQ(times[3], 1'700'000'000'875'000'000);
  std::remove(path.c_str());
  std::remove(script_path.c_str());
}

}  // namespace
}  // namespace rimu::replay
