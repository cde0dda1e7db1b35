#pragma once
// `--paper`: the settings the paper does not print, chosen so that our Tables 2-3 and
// Figs. 5, 7-10 match its numbers (docs/reproduction.md shows how each was found).

#include "tools/mc/trial_model.hpp"

namespace rimu::mc::paper_preset {

inline constexpr double kFalseAlarmProbability = 0.08;  // per group, per epoch
inline constexpr double kDsdThresholdSigma = 3.0;       // T2, in sensor sigmas
inline constexpr double kSigmaMps2 = 0.01;              // irrelevant to EPSA; sets the m/s^2 scale of motion
inline constexpr double kMotionSigmaMps2 = 0.0;         // static vehicle
inline constexpr FaultSigns kSigns = FaultSigns::same;

}  // namespace rimu::mc::paper_preset
