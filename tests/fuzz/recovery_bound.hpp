// The recovery bound of the estimator and control-task fuzz targets: how long
// BetaValid may take to return after a fuzzed prefix, on the code today.
#pragma once

#include <cmath>

#include "betamu/core/plausibility.hpp"
#include "betamu/core/speed.hpp"
#include "betamu/params.hpp"

namespace fuzz {

inline constexpr float kCleanSpeed_mps = 20.0f;  ///< the clean sequence: straight at 72 km/h
/// Slack on the recovery bound, periods: the offset estimates and the
/// filters settle, and the first clean period's speed is one step after v0.
inline constexpr int kRecoverySlackPeriods = 50;

/// The recovery bound that holds on the code today (docs/fuzzing.md). With
/// the clean input the four wheels agree and roll freely (motor currents 0
/// or absent), LongAccel is 0. BetaValid needs a speed estimate of at least
/// observer.min_speed; from a v0 below it the speed estimator (speed.cpp)
/// reaches the wheels' speed thus:
/// - four agreeing free-rolling wheels in good standing are never locked
///   out: the estimate follows them with observer.speed_wheel_tau;
/// - while fewer than four are usable (the prefix made the plausibility
///   checks exclude one), the disagreement counts as slip for at most
///   T_lock = core::kSpeedLockMax_s (the integration holds v0 meanwhile),
///   then the wheels pull with speed_wheel_tau again: the time to
///   observer.min_speed is at most T_lock + speed_wheel_tau ln((20 - v0) /
///   (20 - min_speed));
/// - the clean wheel speeds repeat bit for bit, so once the estimate moves by
///   0.5 m/s all four are excluded as stuck (docs/plausibility.md) and the
///   speed is invalid until they return core::kReturn_s later, re-initialised
///   at the wheels' speed: kReturn_s more.
/// Then (and from any v0 at or above min_speed) an input the fuzzed prefix
/// made the plausibility checks exclude returns after their hysteresis
/// kReturn_s of clean periods, and BetaValid within the matrix's 200 ms after
/// that. This replaced a bound set by observer.speed_slip_tau (100 s: 16 s
/// from v0 = 0, 58 s from -10 m/s) that held before the speed estimator's
/// T_lock rule; it stays below the targets' clean horizons for every v0 the
/// speed's range allows (at most 3.5 s with the default parameters).
inline int recovery_bound_periods(float v0_mps, const betamu::Params& p) {
  const float gap = kCleanSpeed_mps - v0_mps;
  const float need = kCleanSpeed_mps - p.observer.min_speed_mps;
  const float dt_s = 0.001f * static_cast<float>(p.observer.period_ms);
  const float t_s = gap > need ? betamu::core::kSpeedLockMax_s +
                                     p.observer.speed_wheel_tau_s * std::log(gap / need) +
                                     betamu::core::kReturn_s
                               : 0.0f;
  const float exclusion_s = betamu::core::kReturn_s + 0.2f;
  return static_cast<int>(std::ceil((t_s + exclusion_s) / dt_s)) + kRecoverySlackPeriods;
}

}  // namespace fuzz
