#pragma once
// The seed paper's published numbers (Lee, Park, Lee & Kim 2009), as read from
// /work/shared/seed/000_0e7950408b8aa099.txt. Tables 2-3: 10,000 trials at F/N 10, EPSA.

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "fdi/epoch_result.hpp"

namespace rimu::mc::paper {

inline constexpr int kTableTrials = 10000;
inline constexpr double kTableFaultToNoise = 10.0;
inline constexpr int kSweepTrials = 1000;

struct Table2Column {
  int second_sensor;  // the pair is 1-second_sensor (1-based)
  double angle_deg;
  int fault1, fault2, fault3;
};

// Each column sums to 10,000 but for 1-2 (9,999) and 1-7 (9,995): the rest were classified
// "none" or "unclassified", which the table does not print.
inline constexpr std::array<Table2Column, 6> kTable2{{
    {2, 124.18, 130, 9869, 0},
    {3, 97.97, 39, 9961, 0},
    {4, 78.43, 0, 10000, 0},
    {5, 78.43, 0, 10000, 0},
    {6, 97.97, 118, 9882, 0},
    {7, 124.18, 228, 9767, 0},
}};

// Times each sensor 1..7 was isolated. The extracted text lost the 1-7 column but one
// number, 7598, whose row it does not show; by the 1-2 / 1-7 mirror symmetry of the cone it
// is sensor 1's or sensor 7's count, which are equal in expectation.
struct Table3Column {
  int second_sensor;
  std::array<std::optional<int>, 7> isolated;
};

inline constexpr std::array<Table3Column, 6> kTable3{{
    {2, {7630, 7612, 2173, 97, 172, 127, 2057}},
    {3, {9385, 630, 9374, 365, 29, 7, 171}},
    {4, {9296, 702, 701, 9294, 5, 0, 2}},
    {5, {9234, 7, 0, 4, 9238, 758, 759}},
    {6, {9100, 413, 27, 33, 312, 9081, 916}},
    {7, {std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt, std::nullopt}},
}};
inline constexpr int kTable3Pair17Survivor = 7598;

// Values the text quotes from its figures and prose (read off the curves by the authors, so
// rounded; trial counts are 10,000 for Tables 2-3 and 1,000 per F/N point for the figures).
enum class Quantity : std::uint8_t {
  detected,               // classified fault 1, 2 or 3, of all trials
  fault2_class,           // classified fault 2, of all trials
  isolation,              // the figures' isolation rate; which metric it is, docs/reproduction.md works out
  isolation_of_detected,  // the same, of detected trials
  pair_isolated,          // isolated set exactly the faulty pair, of all trials
};

enum class Bound : std::uint8_t { equal, at_most, below, at_least };

// "100%" read off a curve drawn from 1,000 trials: anything that rounds to 100 on the plot.
inline constexpr double kReadAsFull = 99.5;

struct Quote {
  std::string_view source;  // "Fig. 10", "sec. III.1"
  int first_sensor;         // 1-based
  int second_sensor;        // 1-based; 0 for a single fault
  double fault_to_noise;
  fdi::Method method;
  Quantity quantity;
  Bound bound;
  double percent;
  int paper_trials;
  std::string_view words;  // what the paper says, in English
};

inline constexpr std::array<Quote, 23> kQuotes{{
    {"sec. III.1", 1, 4, 10, fdi::Method::epsa, Quantity::detected, Bound::equal, 100.0, kTableTrials,
     "1-4 at F/N 10: 100% detection"},
    {"sec. III.1", 1, 4, 10, fdi::Method::epsa, Quantity::pair_isolated, Bound::at_least, 92.9, kTableTrials,
     "1-4 at F/N 10: isolation accuracy of 92.9% or more"},
    {"sec. III.1", 1, 2, 10, fdi::Method::epsa, Quantity::fault2_class, Bound::at_least, 97.6, kTableTrials,
     "1-2 and 1-7: detection rate of 97.6% or more (Table 2's fault-2 share)"},
    {"sec. III.1", 1, 7, 10, fdi::Method::epsa, Quantity::fault2_class, Bound::at_least, 97.6, kTableTrials,
     "1-2 and 1-7: detection rate of 97.6% or more (Table 2's fault-2 share)"},
    {"sec. III.1", 1, 2, 10, fdi::Method::epsa, Quantity::pair_isolated, Bound::equal, 76.0, kTableTrials,
     "1-2 and 1-7: double-fault isolation accuracy about 76%"},
    {"sec. III.1", 1, 7, 10, fdi::Method::epsa, Quantity::pair_isolated, Bound::equal, 76.0, kTableTrials,
     "1-2 and 1-7: double-fault isolation accuracy about 76%"},
    {"Fig. 5", 1, 2, 6, fdi::Method::epsa, Quantity::isolation_of_detected, Bound::below, 50.0, kSweepTrials,
     "1-2 at F/N 6: double-fault isolation success relative to detection below 50%"},
    {"Fig. 7", 1, 4, 5, fdi::Method::epsa, Quantity::detected, Bound::at_least, kReadAsFull, kSweepTrials,
     "1-4: 100% detection for F/N 5 and above"},
    {"Fig. 7", 1, 4, 10, fdi::Method::epsa, Quantity::detected, Bound::at_least, kReadAsFull, kSweepTrials,
     "1-4: 100% detection for F/N 5 and above"},
    {"Fig. 8", 1, 4, 4, fdi::Method::epsa, Quantity::isolation, Bound::equal, 47.0, kSweepTrials,
     "1-4 at F/N 4: EPSA isolates 47%"},
    {"Fig. 8", 1, 4, 4, fdi::Method::modified_epsa, Quantity::isolation, Bound::equal, 55.0, kSweepTrials,
     "1-4 at F/N 4: Modified-EPSA isolates 55%"},
    {"Fig. 9", 1, 2, 5, fdi::Method::epsa, Quantity::detected, Bound::equal, 69.0, kSweepTrials,
     "1-2 at F/N 5: 69% detection"},
    {"Fig. 9", 1, 4, 5, fdi::Method::epsa, Quantity::detected, Bound::at_least, kReadAsFull, kSweepTrials,
     "1-4 at F/N 5: 100% detection"},
    {"Fig. 10", 1, 2, 1, fdi::Method::epsa, Quantity::isolation, Bound::at_most, 12.0, kSweepTrials,
     "1-2, EPSA: 12% or less for F/N 4 and below"},
    {"Fig. 10", 1, 2, 2, fdi::Method::epsa, Quantity::isolation, Bound::at_most, 12.0, kSweepTrials,
     "1-2, EPSA: 12% or less for F/N 4 and below"},
    {"Fig. 10", 1, 2, 3, fdi::Method::epsa, Quantity::isolation, Bound::at_most, 12.0, kSweepTrials,
     "1-2, EPSA: 12% or less for F/N 4 and below"},
    {"Fig. 10", 1, 2, 4, fdi::Method::epsa, Quantity::isolation, Bound::at_most, 12.0, kSweepTrials,
     "1-2, EPSA: 12% or less for F/N 4 and below"},
    {"Fig. 10", 1, 2, 6, fdi::Method::epsa, Quantity::isolation, Bound::equal, 37.0, kSweepTrials,
     "1-2 at F/N 6: EPSA isolates 37%"},
    {"Fig. 10", 1, 2, 10, fdi::Method::epsa, Quantity::isolation, Bound::equal, 75.0, kSweepTrials,
     "1-2 at F/N 10 and above: EPSA isolates about 75%"},
    {"Fig. 10", 1, 2, 6, fdi::Method::modified_epsa, Quantity::isolation, Bound::equal, 65.0, kSweepTrials,
     "1-2 at F/N 6: Modified-EPSA about 65%"},
    {"Fig. 10", 1, 2, 5, fdi::Method::modified_epsa, Quantity::isolation, Bound::equal, 50.5, kSweepTrials,
     "1-2 at F/N 5: Modified-EPSA 50.5% double-fault isolation success"},
    {"Fig. 10", 1, 2, 5, fdi::Method::epsa, Quantity::isolation_of_detected, Bound::equal, 32.9, kSweepTrials,
     "1-2 at F/N 5: EPSA isolates only 32.9% of the detected faults"},
    {"Fig. 10", 1, 2, 5, fdi::Method::modified_epsa, Quantity::isolation_of_detected, Bound::equal, 73.2, kSweepTrials,
     "1-2 at F/N 5: Modified-EPSA isolates 73.2% of the detected faults"},
}};

}  // namespace rimu::mc::paper
