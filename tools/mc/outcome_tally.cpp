#include "tools/mc/outcome_tally.hpp"

namespace rimu::mc {

void OutcomeTally::add(fdi::FaultClass decided, fdi::SensorSet isolated, fdi::SensorSet faulty, int first_faulty) {
  ++trials;
  ++by_class[static_cast<std::size_t>(decided)];
  for (int k : isolated) ++isolated_by_sensor[static_cast<std::size_t>(k)];
  if (!isolated.empty()) ++any_isolated;
  if (!isolated.empty() && isolated == faulty) ++exact_isolated;
  if (first_faulty >= 0 && isolated.contains(first_faulty)) ++first_isolated;
}

OutcomeTally& OutcomeTally::operator+=(const OutcomeTally& other) {
  trials += other.trials;
  for (std::size_t i = 0; i < by_class.size(); ++i) by_class[i] += other.by_class[i];
  for (std::size_t i = 0; i < isolated_by_sensor.size(); ++i) isolated_by_sensor[i] += other.isolated_by_sensor[i];
  any_isolated += other.any_isolated;
  exact_isolated += other.exact_isolated;
  first_isolated += other.first_isolated;
  return *this;
}

}  // namespace rimu::mc
