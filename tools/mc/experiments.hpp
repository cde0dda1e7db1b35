#pragma once
// The paper's experiments (section III.1 Tables 2-3, section IV Figs. 5 and 7-10), each a
// function of a MonteCarlo so the command line, the report and the tests run the same code.

#include <cstdint>
#include <vector>

#include "fdi/epoch_result.hpp"
#include "fdi/sensor_set.hpp"
#include "tools/mc/monte_carlo.hpp"
#include "tools/mc/trial_model.hpp"

namespace rimu::mc {

// Tables 2 and 3: the double faults 1-2 ... 1-7 (0-based {0, k}).
std::vector<fdi::SensorSet> paper_double_fault_pairs();

struct ScenarioRow {
  FaultScenario scenario;
  double fault_direction_angle_deg = 0.0;  // between v_ci and v_cj; 0 for a single fault
  ScenarioOutcome outcome;
};

// Tables 2 and 3 come from the same trials: one run serves both.
std::vector<ScenarioRow> run_pair_table(const MonteCarlo& mc, double fault_to_noise, FaultSigns signs,
                                        std::int64_t trials, bool with_psa);

// One row per F/N value, the faulty set fixed (a pair for Figs. 5 and 7-10, one sensor for
// the single-fault curve of Fig. 7).
std::vector<ScenarioRow> run_sweep(const MonteCarlo& mc, fdi::SensorSet faulty, const std::vector<double>& fn_values,
                                   FaultSigns signs, std::int64_t trials, bool with_psa);

// Fault-free trials: every isolation is a false one.
ScenarioRow run_false_alarm(const MonteCarlo& mc, std::int64_t trials);

// Fault-direction angle of sensors i and j (0-based), Table 2's second row.
double fault_direction_angle_deg(const fdi::Geometry& geometry, int i, int j);

}  // namespace rimu::mc
