#pragma once
// Detection thresholds from a false-alarm probability (section III.2: for a group of g
// healthy sensors FD / sigma^2 is chi-square with g - 3 degrees of freedom, [10]).

namespace rimu::fdi {

// The (1 - false_alarm_probability) quantile of chi-square with `degrees_of_freedom`.
// Throws ConfigurationError for a probability outside (0, 1) or fewer than 1 degree of freedom.
double chi_square_threshold(double false_alarm_probability, int degrees_of_freedom);

// The same quantile times sigma^2: the FD threshold in (m/s^2)^2.
double fd_threshold(double false_alarm_probability, int degrees_of_freedom, double sigma_mps2);

}  // namespace rimu::fdi
