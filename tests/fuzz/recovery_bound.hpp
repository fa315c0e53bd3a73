// The recovery bound of the estimator and control-task fuzz targets: how long
// BetaValid may take to return after a fuzzed prefix, on the code today.
#pragma once

#include <cmath>

#include "betamu/core/plausibility.hpp"
#include "betamu/params.hpp"

namespace fuzz {

inline constexpr float kCleanSpeed_mps = 20.0f;  ///< the clean sequence: straight at 72 km/h
/// Slack on the recovery bound, periods: the offset estimates and the
/// filters settle, and the first clean period's speed is one step after v0.
inline constexpr int kRecoverySlackPeriods = 50;

/// The recovery bound that holds on the code today (docs/fuzzing.md): with
/// the clean input the wheels roll freely (no motor current), so a speed
/// estimate v0 that disagrees with them by more than the speed estimator's
/// tolerance counts as slip and is pulled towards them with
/// observer.speed_slip_tau (speed.cpp): v(t) = v_w - (v_w - v0) exp(-t/tau).
/// BetaValid needs v >= observer.min_speed, reached after
/// tau ln((v_w - v0) / (v_w - v_min)): 16 s from v0 = 0 (the power-up case),
/// 58 s from -10 m/s. That is the bound asserted, plus kRecoverySlackPeriods;
/// beyond the kCleanPeriods horizon the target asserts the convergence rate
/// instead (the speed error at the horizon at most (v_w - v0) exp(-T/tau) plus
/// the tolerance). An input the fuzzed prefix made the plausibility checks
/// exclude (docs/plausibility.md) returns after their hysteresis
/// core::kReturn_s of clean periods, and BetaValid within the matrix's
/// 200 ms after that: that time is added (the two can follow each other).
inline int recovery_bound_periods(float v0_mps, const betamu::Params& p) {
  const float gap = kCleanSpeed_mps - v0_mps;
  const float need = kCleanSpeed_mps - p.observer.min_speed_mps;
  const float dt_s = 0.001f * static_cast<float>(p.observer.period_ms);
  const float t_s = gap > need ? p.observer.speed_slip_tau_s * std::log(gap / need) : 0.0f;
  const float exclusion_s = betamu::core::kReturn_s + 0.2f;
  return static_cast<int>(std::ceil((t_s + exclusion_s) / dt_s)) + kRecoverySlackPeriods;
}

}  // namespace fuzz
