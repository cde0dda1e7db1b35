// `rimuctl report`: the real rimuctl running the real rimud and gnuplot on the sample log. The
// PNG's header says its size; the kept gnuplot script and epoch CSV say which panels and
// series it drew; an unreadable log, a log without epochs and a missing rimud are refused.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "tests/daemon/rimud_process.hpp"
#include "tools/rimuctl/flight_report.hpp"

namespace {

using rimu::test::read_file;
using rimu::test::run_process;

const std::string kRimuctl = RIMUCTL_PATH;
const std::string kRimud = RIMUD_PATH;
const std::string kSample = SAMPLE_LOG;

struct PngSize {
  bool is_png = false;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
};

// The signature, then the IHDR chunk first: width and height big-endian at bytes 16-23.
PngSize png_size(const std::string& path) {
  const std::string bytes = read_file(path);
  PngSize out;
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || bytes.compare(12, 4, "IHDR") != 0) {
    return out;
  }
  const auto be32 = [&bytes](std::size_t at) {
    std::uint32_t v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  out.is_png = true;
  out.width = be32(16);
  out.height = be32(20);
  return out;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// The epoch CSV's legend of s<k>_state ("# ... s<k>_state: 0 ok, 1 suspect, ..."), as
// number-name pairs: what rimud can write, for the report to have a colour for each.
std::vector<std::pair<int, std::string>> state_legend(const std::string& csv_text) {
  const std::string marker = "s<k>_state: ";
  std::vector<std::pair<int, std::string>> states;
  const std::size_t at = csv_text.find(marker);
  if (at == std::string::npos) return states;
  std::istringstream legend(csv_text.substr(at + marker.size(), csv_text.find('\n', at) - at - marker.size()));
  std::string entry;
  while (std::getline(legend, entry, ',')) {
    std::istringstream words(entry);
    int number = -1;
    std::string name;
    if (words >> number >> name) states.emplace_back(number, name);
  }
  return states;
}

class FlightReport : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = rimu::test::make_temp_dir("rimuctl-report"); }
  void TearDown() override { (void)std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

TEST_F(FlightReport, DrawsTheSampleLogInFourPanels) {
  const std::string png = path("flight.png");
  const auto r =
      run_process({kRimuctl, "report", kSample, "-o", png, "--keep", "--rimud", kRimud, "--size", "900x1100"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const PngSize size = png_size(png);
  ASSERT_TRUE(size.is_png) << png;
  EXPECT_EQ(size.width, 900U);
  EXPECT_EQ(size.height, 1100U);

  // The script: four panels, each concern's series, every sensor in each per-sensor panel.
  const std::string script = read_file(path("flight.gp"));
  EXPECT_NE(script.find("set multiplot layout 4,1"), std::string::npos) << script;
  EXPECT_EQ(count(script, "\nplot "), 4U) << script;
  for (const char* title : {"'sensor states'", "fault estimates", "bias estimates", "statistic / threshold"}) {
    EXPECT_NE(script.find(title), std::string::npos) << title;
  }
  for (int k = 1; k <= 7; ++k) {
    const std::string s = "s" + std::to_string(k);
    EXPECT_EQ(count(script, "'" + s + "_state'"), 1U) << s;
    EXPECT_EQ(count(script, "'" + s + "_fault_mps2'"), 1U) << s;
    EXPECT_EQ(count(script, "'" + s + "_bias_mps2'"), 1U) << s;
  }
  EXPECT_NE(script.find("column('parity_d')/column('parity_threshold')"), std::string::npos);
  EXPECT_NE(script.find("'sequential_evidence'"), std::string::npos);
  EXPECT_NE(script.find("title 'threshold'"), std::string::npos);
  // Every state rimud writes has its own colour and key entry (linetype 101 + its number);
  // `settling` is the first state of every sensor in the sample.
  const auto legend = state_legend(read_file(path("flight.csv")));
  ASSERT_EQ(legend.size(), 6U) << "ok, suspect, faulty, stale, invalid, settling";
  for (const auto& [number, name] : legend) {
    const std::string linetype = std::to_string(101 + number);
    EXPECT_EQ(count(script, "set linetype " + linetype + " lc rgb '#"), 1U) << name;
    EXPECT_EQ(count(script, "keyentry with lines lw 10 lc " + linetype + " title '" + name + "'"), 1U) << name;
  }

  // The data: every epoch rimud replayed, and the sample's fault (node 3 faulty from 4 s).
  std::ifstream csv(path("flight.csv"));
  std::string line;
  std::string header;
  std::vector<std::string> rows;
  while (std::getline(csv, line)) {
    if (line.empty() || line.front() == '#') continue;
    if (header.empty()) header = line;
    else rows.push_back(line);
  }
  const rimu::rimuctl::EpochCsvLayout layout = rimu::rimuctl::parse_epoch_csv_header(header);
  EXPECT_EQ(layout.sensor_count, 7);
  EXPECT_NE(r.err.find(std::to_string(rows.size()) + " epochs"), std::string::npos) << r.err;
  ASSERT_GT(rows.size(), 1000U);  // 12 s at 100 Hz
  const auto field = [](const std::string& row, int column) {
    std::size_t start = 0;
    for (int i = 1; i < column; ++i) start = row.find(',', start) + 1;
    return row.substr(start, row.find(',', start) - start);
  };
  EXPECT_EQ(field(rows.front(), layout.column("s3_state")), "5");  // settling: the clocks settle first
  EXPECT_EQ(field(rows.back(), layout.column("s3_state")), "2");   // faulty
  EXPECT_EQ(field(rows.back(), layout.column("s1_state")), "0");
  EXPECT_GT(std::stod(field(rows.back(), layout.column("s3_fault_mps2"))), 0.02);
}

TEST_F(FlightReport, AnUnreadableLogIsRefusedWithRimudsHint) {
  const std::string log = path("screen.txt");
  rimu::test::write_file(log,
                         "  can0  101   [8]  00 11 22 33 44 55 66 77\n  can0  102   [8]  00 11 22 33 44 55 66 77\n");
  const std::string png = path("none.png");
  const auto r = run_process({kRimuctl, "report", log, "-o", png, "--rimud", kRimud});
  EXPECT_EQ(r.exit_status, 1) << r.err;
  EXPECT_NE(r.err.find("candump's screen format"), std::string::npos) << r.err;  // rimud's
  EXPECT_NE(r.err.find("exit 65"), std::string::npos) << r.err;
  EXPECT_FALSE(std::ifstream(png).good());
}

TEST_F(FlightReport, ALogWithoutEpochsHasNothingToDraw) {
  const std::string log = path("foreign.log");
  rimu::test::write_file(log, "(1700000000.000000) can0 3A0#0011\n(1700000000.001000) can0 3A0#0011\n");
  const auto r = run_process({kRimuctl, "report", log, "-o", path("none.png"), "--rimud", kRimud});
  EXPECT_EQ(r.exit_status, 1) << r.err;
  EXPECT_NE(r.err.find("no epochs"), std::string::npos) << r.err;
}

TEST_F(FlightReport, AMissingRimudOrBadSizeIsAUsageProblem) {
  const auto missing =
      run_process({kRimuctl, "report", kSample, "-o", path("x.png"), "--rimud", path("no-such-rimud")});
  EXPECT_EQ(missing.exit_status, 2) << missing.err;
  EXPECT_NE(missing.err.find("no-such-rimud"), std::string::npos) << missing.err;
  const auto size = run_process({kRimuctl, "report", kSample, "-o", path("x.png"), "--size", "12x"});
  EXPECT_NE(size.exit_status, 0);
  EXPECT_NE(size.err.find("WIDTHxHEIGHT"), std::string::npos) << size.err;
}

TEST(FlightReportHeader, NamesTheMissingColumn) {
  EXPECT_THROW((void)rimu::rimuctl::parse_epoch_csv_header("t_s,epoch"), rimu::rimuctl::ReportError);
  const auto layout = rimu::rimuctl::parse_epoch_csv_header(
      "t_s,epoch,in_use,parity_d,parity_threshold,sequential_evidence,s1_state,s1_fault_mps2,s1_bias_mps2,s1_evidence");
  EXPECT_EQ(layout.sensor_count, 1);
  EXPECT_EQ(layout.column("parity_d"), 4);
}

}  // namespace
