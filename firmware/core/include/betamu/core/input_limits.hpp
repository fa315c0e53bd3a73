// The range check of every estimator input, in one place: a value beyond its
// bound (or not finite) is invalid for every stage (validate_inputs,
// signals.cpp; the speed stage also bounds the values it is handed derived:
// the offset-corrected gamma and a_x, v_y, K_t i). These are representation bounds (what no sensor of
// a road vehicle can ever read), not plausibility bounds; the physical
// cross-checks and rate limits are in plausibility.hpp (docs/plausibility.md).
#pragma once

namespace betamu::core {

inline constexpr float kYawRateMax_radps = 5.0f;       ///< |yaw rate|: 286 deg/s, beyond any spin, rad/s
inline constexpr float kAccelMax_mps2 = 50.0f;         ///< |LatAccel|, |LongAccel|: 5 g, m/s^2
inline constexpr float kRoadWheelMax_rad = 1.0f;       ///< |road-wheel angle|: 57 deg, past any steering lock, rad
inline constexpr float kWheelSpeedMax_radps = 600.0f;  ///< |wheel speed|: 600 rad/s = 600 km/h at r 0.28 m, rad/s
/// The wheel-speed signals' full scale (int16 x 0.01 rad/s, docs/can-protocol.md):
/// a reading there is the sender's clamp, not a measurement; its rate of change
/// (the wheel's J omega_dot in the driving-force observer) is unknown, rad/s.
inline constexpr float kWheelSpeedFullScale_radps = 327.67f;
inline constexpr float kCurrentMax_a = 2000.0f;        ///< |motor current|, A
inline constexpr float kGroundSpeedMax_mps = 150.0f;   ///< |GROUND_SPEED|: 540 km/h, m/s
inline constexpr float kLateralSpeedMax_mps = 100.0f;  ///< |v_y| estimate accepted by the speed estimator, m/s
inline constexpr float kWheelTorqueMax_nm = 1.0e5f;    ///< |K_t i| accepted by the speed estimator: 25 x the
                                                       ///< default K_t x kCurrentMax_a, N m

}  // namespace betamu::core
