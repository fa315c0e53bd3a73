// Small float helpers shared by the estimation core. Single precision only.
#pragma once

#include <cmath>

namespace betamu::core {

inline constexpr float kPi = 3.14159265358979f;
inline constexpr float kTwoOverPi = 0.636619772f;
inline constexpr float kGravity_mps2 = 9.80665f;  ///< standard gravity, m/s^2

inline float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
inline float absf(float x) { return std::fabs(x); }
inline float maxf(float a, float b) { return a > b ? a : b; }
inline float minf(float a, float b) { return a < b ? a : b; }
inline bool finite(float x) { return std::isfinite(x); }
inline float signf(float x) { return x < 0.0f ? -1.0f : 1.0f; }
/// x if finite and within [-lim, lim], else nullopt-like: returns false.
inline bool usable(float x, float lim) { return std::isfinite(x) && std::fabs(x) <= lim; }

/// Coefficient of a first-order low-pass y += a (x - y) with cut-off fc_hz at
/// sample time dt_s (exact for a held input: a = 1 - exp(-2 pi fc dt)).
inline float lowpass_coeff(float fc_hz, float dt_s) {
  return 1.0f - std::exp(-2.0f * kPi * fc_hz * dt_s);
}
/// The same from a time constant tau_s.
inline float tau_coeff(float tau_s, float dt_s) { return 1.0f - std::exp(-dt_s / tau_s); }

}  // namespace betamu::core
