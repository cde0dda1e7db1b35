#include "tools/mc/experiments.hpp"

#include "fdi/parity_matrix.hpp"

namespace rimu::mc {

std::vector<fdi::SensorSet> paper_double_fault_pairs() {
  std::vector<fdi::SensorSet> pairs;
  for (int k = 1; k < fdi::Geometry::kPaperSensorCount; ++k) pairs.push_back(fdi::SensorSet{0, k});
  return pairs;
}

double fault_direction_angle_deg(const fdi::Geometry& geometry, int i, int j) {
  return fdi::ParityMatrix(geometry.axes()).fault_direction_angle_deg(i, j);
}

namespace {

ScenarioRow run_row(const MonteCarlo& mc, const FaultScenario& scenario, std::int64_t trials, bool with_psa) {
  ScenarioRow row;
  row.scenario = scenario;
  if (scenario.faulty.size() == 2) {
    const int i = scenario.faulty.lowest();
    row.fault_direction_angle_deg = fault_direction_angle_deg(mc.geometry(), i, scenario.faulty.without(i).lowest());
  }
  row.outcome = mc.run(scenario, trials, with_psa);
  return row;
}

}  // namespace

std::vector<ScenarioRow> run_pair_table(const MonteCarlo& mc, double fault_to_noise, FaultSigns signs,
                                        std::int64_t trials, bool with_psa) {
  std::vector<ScenarioRow> rows;
  for (fdi::SensorSet pair : paper_double_fault_pairs()) {
    rows.push_back(run_row(mc, FaultScenario{pair, fault_to_noise, signs}, trials, with_psa));
  }
  return rows;
}

std::vector<ScenarioRow> run_sweep(const MonteCarlo& mc, fdi::SensorSet faulty, const std::vector<double>& fn_values,
                                   FaultSigns signs, std::int64_t trials, bool with_psa) {
  std::vector<ScenarioRow> rows;
  rows.reserve(fn_values.size());
  for (double fn : fn_values) rows.push_back(run_row(mc, FaultScenario{faulty, fn, signs}, trials, with_psa));
  return rows;
}

ScenarioRow run_false_alarm(const MonteCarlo& mc, std::int64_t trials) {
  return run_row(mc, FaultScenario{fdi::SensorSet{}, 0.0, FaultSigns::same}, trials, true);
}

}  // namespace rimu::mc
