#include "tools/mc/report_format.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "tools/mc/paper_reference.hpp"

namespace rimu::mc {
namespace {

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

// Shortest text that reads back as the same double, without exponents for whole numbers
// (F/N 10 prints as "10", not "1e+01"): F/N and settings in CSVs and headers.
std::string number(double value) {
  char buffer[64];
  if (std::abs(value) < 1e15 && value == std::floor(value)) {
    std::snprintf(buffer, sizeof buffer, "%.0f", value);
    return buffer;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
    if (std::stod(buffer) == value) break;
  }
  return buffer;
}

std::string percent(std::int64_t count, std::int64_t of) {
  if (of == 0) return "-";
  return fixed(100.0 * static_cast<double>(count) / static_cast<double>(of), 1);
}

std::string pad(const std::string& text, std::size_t width) {
  return text.size() >= width ? text : std::string(width - text.size(), ' ') + text;
}

std::string pad_right(const std::string& text, std::size_t width) {
  return text.size() >= width ? text : text + std::string(width - text.size(), ' ');
}

using fdi::FaultClass;

const paper::Table2Column* paper_table2(const FaultScenario& s) {
  for (const auto& c : paper::kTable2) {
    if (s.faulty == fdi::SensorSet{0, c.second_sensor - 1}) return &c;
  }
  return nullptr;
}

const paper::Table3Column* paper_table3(const FaultScenario& s) {
  for (const auto& c : paper::kTable3) {
    if (s.faulty == fdi::SensorSet{0, c.second_sensor - 1}) return &c;
  }
  return nullptr;
}

}  // namespace

void write_run_description(std::ostream& out, const RunDescription& run) {
  const MonteCarloSettings& s = run.settings;
  out << "rimu-mc " << run.command << (run.paper_preset ? " (paper preset)" : "") << ": 7-sensor cone, sigma "
      << number(s.conditions.sigma_mps2) << " m/s^2, false-alarm probability " << number(s.false_alarm_probability)
      << " per group, T2 " << number(s.dsd_threshold_sigma) << " sigma, motion "
      << number(s.conditions.motion_sigma_mps2) << " m/s^2 between epochs, "
      << (s.conditions.misalignment_mrad > 0.0
              ? "misalignment " + number(s.conditions.misalignment_mrad) + " mrad (IMU " +
                    std::to_string(s.conditions.misalignment_seed) + "), "
              : std::string())
      << "fault signs " << to_string(run.signs) << ", seed " << s.seed << "\n";
}

void write_table2_csv(std::ostream& out, const std::vector<ScenarioRow>& rows, fdi::Method method) {
  out << "method,pair,fn,angle_deg,trials,fault1,fault2,fault3,none,unclassified\n";
  for (const ScenarioRow& row : rows) {
    const OutcomeTally& t = row.outcome.of(method);
    out << to_string(method) << ',' << scenario_label(row.scenario.faulty) << ',' << number(row.scenario.fault_to_noise)
        << ',' << fixed(row.fault_direction_angle_deg, 2) << ',' << t.trials << ',' << t.count(FaultClass::fault1)
        << ',' << t.count(FaultClass::fault2) << ',' << t.count(FaultClass::fault3) << ',' << t.count(FaultClass::none)
        << ',' << t.count(FaultClass::unclassified) << '\n';
  }
}

void write_table3_csv(std::ostream& out, const std::vector<ScenarioRow>& rows, fdi::Method method) {
  out << "method,pair,fn,trials,s1,s2,s3,s4,s5,s6,s7,pair_isolated\n";
  for (const ScenarioRow& row : rows) {
    const OutcomeTally& t = row.outcome.of(method);
    out << to_string(method) << ',' << scenario_label(row.scenario.faulty) << ',' << number(row.scenario.fault_to_noise)
        << ',' << t.trials;
    for (int k = 0; k < fdi::Geometry::kPaperSensorCount; ++k)
      out << ',' << t.isolated_by_sensor[static_cast<std::size_t>(k)];
    out << ',' << t.exact_isolated << '\n';
  }
}

void write_sweep_csv(std::ostream& out, const std::vector<ScenarioRow>& rows, const std::vector<fdi::Method>& methods) {
  out << "method,pair,fn,trials,detected,fault1,fault2,fault3,none,unclassified,isolated_first,isolated_pair\n";
  for (fdi::Method method : methods) {
    for (const ScenarioRow& row : rows) {
      const OutcomeTally& t = row.outcome.of(method);
      out << to_string(method) << ',' << scenario_label(row.scenario.faulty) << ','
          << number(row.scenario.fault_to_noise) << ',' << t.trials << ',' << t.detected() << ','
          << t.count(FaultClass::fault1) << ',' << t.count(FaultClass::fault2) << ',' << t.count(FaultClass::fault3)
          << ',' << t.count(FaultClass::none) << ',' << t.count(FaultClass::unclassified) << ',' << t.first_isolated
          << ',' << t.exact_isolated << '\n';
    }
  }
}

void write_false_alarm_csv(std::ostream& out, const ScenarioRow& row, const std::vector<fdi::Method>& methods) {
  out << "method,trials,any_isolated,detected,fault1,fault2,fault3,unclassified\n";
  for (fdi::Method method : methods) {
    const OutcomeTally& t = row.outcome.of(method);
    out << to_string(method) << ',' << t.trials << ',' << t.any_isolated << ',' << t.detected() << ','
        << t.count(FaultClass::fault1) << ',' << t.count(FaultClass::fault2) << ',' << t.count(FaultClass::fault3)
        << ',' << t.count(FaultClass::unclassified) << '\n';
  }
}

void write_table2_text(std::ostream& out, const std::vector<ScenarioRow>& rows, fdi::Method method, bool with_paper) {
  out << "Fault classification by " << to_string(method) << " (Table 2)";
  if (!rows.empty()) {
    out << ", F/N " << number(rows.front().scenario.fault_to_noise) << ", " << rows.front().outcome.of(method).trials
        << " trials per pair";
  }
  out << (with_paper ? "; paper's counts in brackets" : "") << "\n\n";
  const std::size_t w = with_paper ? 15 : 8;
  out << pad_right("pair", 6) << pad("angle_deg", 10) << pad("fault1", w) << pad("fault2", w) << pad("fault3", w)
      << pad("none", 8) << pad("unclass.", 10) << pad("detected_%", 12) << "\n";
  for (const ScenarioRow& row : rows) {
    const OutcomeTally& t = row.outcome.of(method);
    const paper::Table2Column* p = with_paper ? paper_table2(row.scenario) : nullptr;
    auto cell = [&](FaultClass c, int paper_count) {
      std::string text = std::to_string(t.count(c));
      if (p != nullptr) text += " [" + std::to_string(paper_count) + "]";
      return pad(text, w);
    };
    out << pad_right(scenario_label(row.scenario.faulty), 6) << pad(fixed(row.fault_direction_angle_deg, 2), 10)
        << cell(FaultClass::fault1, p ? p->fault1 : 0) << cell(FaultClass::fault2, p ? p->fault2 : 0)
        << cell(FaultClass::fault3, p ? p->fault3 : 0) << pad(std::to_string(t.count(FaultClass::none)), 8)
        << pad(std::to_string(t.count(FaultClass::unclassified)), 10) << pad(percent(t.detected(), t.trials), 12)
        << "\n";
  }
}

void write_table3_text(std::ostream& out, const std::vector<ScenarioRow>& rows, fdi::Method method, bool with_paper) {
  out << "Times each sensor was isolated by " << to_string(method) << " (Table 3)";
  if (!rows.empty()) {
    out << ", F/N " << number(rows.front().scenario.fault_to_noise) << ", " << rows.front().outcome.of(method).trials
        << " trials per pair";
  }
  out << (with_paper ? "; paper's counts in brackets" : "") << "\n\n";
  const std::size_t w = with_paper ? 14 : 7;
  out << pad_right("pair", 6);
  for (int k = 1; k <= fdi::Geometry::kPaperSensorCount; ++k)
    out << pad(std::string(1, 's').append(std::to_string(k)), w);
  out << pad("pair_exact", 12) << pad("pair_%", 8) << "\n";
  for (const ScenarioRow& row : rows) {
    const OutcomeTally& t = row.outcome.of(method);
    const paper::Table3Column* p = with_paper ? paper_table3(row.scenario) : nullptr;
    out << pad_right(scenario_label(row.scenario.faulty), 6);
    for (int k = 0; k < fdi::Geometry::kPaperSensorCount; ++k) {
      const auto i = static_cast<std::size_t>(k);
      std::string text = std::to_string(t.isolated_by_sensor[i]);
      if (p != nullptr) {
        // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on a chain of string '+'.
        text.append(" [").append(p->isolated[i] ? std::to_string(*p->isolated[i]) : "?").append("]");
      }
      out << pad(text, w);
    }
    out << pad(std::to_string(t.exact_isolated), 12) << pad(percent(t.exact_isolated, t.trials), 8) << "\n";
  }
  if (with_paper) {
    out << "(the paper's 1-7 column survives only as one count, " << paper::kTable3Pair17Survivor
        << ", of sensor 1 or 7)\n";
  }
}

void write_sweep_text(std::ostream& out, const std::vector<ScenarioRow>& rows,
                      const std::vector<fdi::Method>& methods) {
  if (rows.empty()) return;
  out << "F/N sweep of " << (rows.front().scenario.faulty.size() == 1 ? "single fault " : "double fault ")
      << scenario_label(rows.front().scenario.faulty) << ", " << rows.front().outcome.epsa.trials
      << " trials per point; percentages of all trials, [of detected]\n\n";
  out << pad_right("method", 15) << pad("F/N", 6) << pad("detected_%", 12) << pad("fault1", 8) << pad("fault2", 8)
      << pad("fault3", 8) << pad("first_isolated_%", 20) << pad("pair_isolated_%", 20) << "\n";
  for (fdi::Method method : methods) {
    for (const ScenarioRow& row : rows) {
      const OutcomeTally& t = row.outcome.of(method);
      out << pad_right(std::string(to_string(method)), 15) << pad(number(row.scenario.fault_to_noise), 6)
          << pad(percent(t.detected(), t.trials), 12) << pad(std::to_string(t.count(FaultClass::fault1)), 8)
          << pad(std::to_string(t.count(FaultClass::fault2)), 8) << pad(std::to_string(t.count(FaultClass::fault3)), 8)
          << pad(percent(t.first_isolated, t.trials) + " [" + percent(t.first_isolated, t.detected()) + "]", 20)
          << pad(percent(t.exact_isolated, t.trials) + " [" + percent(t.exact_isolated, t.detected()) + "]", 20)
          << "\n";
    }
  }
}

void write_false_alarm_text(std::ostream& out, const ScenarioRow& row, const std::vector<fdi::Method>& methods) {
  out << "Fault-free trials, " << row.outcome.epsa.trials << " of them: how often a method cries fault\n\n";
  out << pad_right("method", 15) << pad("any_isolated", 14) << pad("rate_%", 8) << pad("detected", 10)
      << pad("fault1", 8) << pad("fault2", 8) << pad("fault3", 8) << pad("unclass.", 10) << "\n";
  for (fdi::Method method : methods) {
    const OutcomeTally& t = row.outcome.of(method);
    out << pad_right(std::string(to_string(method)), 15) << pad(std::to_string(t.any_isolated), 14)
        << pad(percent(t.any_isolated, t.trials), 8) << pad(std::to_string(t.detected()), 10)
        << pad(std::to_string(t.count(FaultClass::fault1)), 8) << pad(std::to_string(t.count(FaultClass::fault2)), 8)
        << pad(std::to_string(t.count(FaultClass::fault3)), 8)
        << pad(std::to_string(t.count(FaultClass::unclassified)), 10) << "\n";
  }
}

void write_paper_quotes_csv(std::ostream& out) {
  out << "source,pair,fn,method,quantity,bound,percent\n";
  for (const paper::Quote& q : paper::kQuotes) {
    const char* quantity = "";
    switch (q.quantity) {
      case paper::Quantity::detected: quantity = "detected"; break;
      case paper::Quantity::fault2_class: quantity = "fault2"; break;
      case paper::Quantity::isolation: quantity = "isolation"; break;
      case paper::Quantity::isolation_of_detected: quantity = "isolation_of_detected"; break;
      case paper::Quantity::pair_isolated: quantity = "pair_isolated"; break;
    }
    const char* bound = "";
    switch (q.bound) {
      case paper::Bound::equal: bound = "equal"; break;
      case paper::Bound::at_most: bound = "at_most"; break;
      case paper::Bound::below: bound = "below"; break;
      case paper::Bound::at_least: bound = "at_least"; break;
    }
    out << q.source << ',' << q.first_sensor;  // sources hold no commas: no quoting needed
    if (q.second_sensor != 0) out << '-' << q.second_sensor;
    out << ',' << number(q.fault_to_noise) << ',' << to_string(q.method) << ',' << quantity << ',' << bound << ','
        << number(q.percent) << '\n';
  }
}

}  // namespace rimu::mc
