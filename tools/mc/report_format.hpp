#pragma once
// The experiments' results as CSV (the contract scripts and plots read) and as tables for a
// person. Writers only format; they run nothing.

#include <ostream>
#include <string>
#include <vector>

#include "fdi/epoch_result.hpp"
#include "tools/mc/experiments.hpp"

namespace rimu::mc {

// What produced the numbers, printed above a human-readable table so a pasted table still
// says how it was made.
struct RunDescription {
  std::string command;  // e.g. "table2"
  MonteCarloSettings settings;
  FaultSigns signs = FaultSigns::same;
  bool paper_preset = false;
};

void write_run_description(std::ostream& out, const RunDescription& run);

void write_table2_csv(std::ostream& out, const std::vector<ScenarioRow>& rows, fdi::Method method);
void write_table3_csv(std::ostream& out, const std::vector<ScenarioRow>& rows, fdi::Method method);
void write_sweep_csv(std::ostream& out, const std::vector<ScenarioRow>& rows, const std::vector<fdi::Method>& methods);
void write_false_alarm_csv(std::ostream& out, const ScenarioRow& row, const std::vector<fdi::Method>& methods);

// `with_paper`: print the paper's Table 2 / 3 counts beside ours (only meaningful at F/N 10).
void write_table2_text(std::ostream& out, const std::vector<ScenarioRow>& rows, fdi::Method method, bool with_paper);
void write_table3_text(std::ostream& out, const std::vector<ScenarioRow>& rows, fdi::Method method, bool with_paper);
void write_sweep_text(std::ostream& out, const std::vector<ScenarioRow>& rows, const std::vector<fdi::Method>& methods);
void write_false_alarm_text(std::ostream& out, const ScenarioRow& row, const std::vector<fdi::Method>& methods);

// paper::kQuotes as CSV: source,pair,fn,method,quantity,bound,percent.
void write_paper_quotes_csv(std::ostream& out);

}  // namespace rimu::mc
