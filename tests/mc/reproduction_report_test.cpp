#include "tools/mc/reproduction_report.hpp"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "tools/mc/paper_reference.hpp"

namespace rimu::mc {
namespace {

std::string write_template(const std::string& name, const std::string& text) {
  std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string report_error_of(const std::string& path) {
  std::ostringstream out;
  try {
    write_reproduction_report(out, path, 1);
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(out.str().empty()) << "nothing is written before the template is known good";
    return e.what();
  }
  return "(no error)";
}

TEST(ReproductionReport, FillsPlaceholdersAndKeepsTheRest) {
  const std::string path = write_template("settings.md.in", "# Title\nbefore {{settings}} after\nplain\n");
  std::ostringstream out;
  write_reproduction_report(out, path, 1);
  const std::string text = out.str();
  EXPECT_EQ(text.rfind("# Title\nbefore | setting |", 0), 0U) << text;
  EXPECT_NE(text.find("| false-alarm probability per parity group | 0.08 |"), std::string::npos) << text;
  EXPECT_NE(text.find(" after\nplain\n"), std::string::npos) << text;
  std::remove(path.c_str());
}

TEST(ReproductionReport, NamesTheFileLineAndPlaceholderOfATypo) {
  const std::string path = write_template("typo.md.in", "{{settings}}\n\n{{tabel2}}\n");
  EXPECT_EQ(report_error_of(path), path + ":3: unknown placeholder {{tabel2}}");
  const std::string open = write_template("open.md.in", "text {{settings\n");
  EXPECT_EQ(report_error_of(open), open + ":1: '{{' without '}}'");
  EXPECT_EQ(report_error_of("/nonexistent/template.md.in"), "/nonexistent/template.md.in: cannot be read");
  std::remove(path.c_str());
  std::remove(open.c_str());
}

// A prose number is a value placeholder: inline, computed from the same settings as the
// tables, and a misspelt one fails before anything is written.
TEST(ReproductionReport, FillsValuePlaceholdersInline) {
  const std::string path =
      write_template("values.md.in", "at {{v:pfa_pct}}% per group, T2 = 3: {{v:t2_healthy_flag_pct}}%\n");
  std::ostringstream out;
  write_reproduction_report(out, path, 1);
  EXPECT_EQ(out.str(), "at 8% per group, T2 = 3: 3.4%\n");
  const std::string typo = write_template("value_typo.md.in", "{{v:pfa_pct}}\n{{v:pfa_percent}}\n");
  EXPECT_EQ(report_error_of(typo), typo + ":2: unknown value {{v:pfa_percent}}");
  std::remove(path.c_str());
  std::remove(typo.c_str());
}

// The transcription of the paper's tables obeys the paper's own invariants: every column of
// Table 3 sums to fault1 + 2 x fault2 of Table 2, and Table 2's columns to at most 10,000.
TEST(PaperReference, Table3ColumnsSumToTable2Isolations) {
  for (std::size_t c = 0; c < paper::kTable2.size(); ++c) {
    const auto& t2 = paper::kTable2[c];
    EXPECT_LE(t2.fault1 + t2.fault2 + t2.fault3, paper::kTableTrials);
    const auto& t3 = paper::kTable3[c];
    ASSERT_EQ(t3.second_sensor, t2.second_sensor);
    if (!t3.isolated[0]) continue;  // 1-7: lost in the extracted text
    int sum = 0;
    for (const auto& count : t3.isolated) sum += *count;
    EXPECT_EQ(sum, t2.fault1 + 2 * (t2.fault2 + t2.fault3)) << "pair 1-" << t2.second_sensor;
  }
}

}  // namespace
}  // namespace rimu::mc
