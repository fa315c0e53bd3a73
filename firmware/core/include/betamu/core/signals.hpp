// The estimator's inputs, raw and validated. EstimatorInputs is what the
// control task hands over; Signals is the same period after the validation
// stage (validate_inputs: configured, flagged valid, finite and within the
// representation bounds of input_limits.hpp) and the plausibility stage
// (Estimator: an implausible input is excluded, plausibility.hpp). Every
// stage of Estimator::step reads the one Signals by const reference
// (docs/observer.md, "One step").
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "betamu/params.hpp"

namespace betamu::core {

/// One control period's inputs, already validated by the receive checks.
/// A *_valid flag of false means "do not use the value" (missing, stale beyond
/// 100 ms, Valid bit 0, or an input the vehicle does not have). The
/// estimator checks again: a non-finite or physically impossible value is
/// treated as invalid.
struct EstimatorInputs {
  std::uint64_t time_us = 0;              ///< tick time, monotonic, us
  float yaw_rate_radps = 0.0f;            ///< measured yaw rate, rad/s
  bool yaw_rate_valid = false;
  float lat_accel_mps2 = 0.0f;            ///< measured lateral acceleration at the CG, m/s^2
  bool lat_accel_valid = false;
  float long_accel_mps2 = 0.0f;           ///< measured longitudinal acceleration, m/s^2
  bool long_accel_valid = false;
  float road_wheel_angle_rad = 0.0f;      ///< front road-wheel angle delta_f, rad
  bool steering_valid = false;
  float wheel_speed_radps[4] = {};        ///< wheel angular speeds, rad/s
  bool wheel_speed_valid[4] = {};
  float motor_current_a[4] = {};          ///< q-axis motor currents, A
  bool motor_current_valid[4] = {};
  float ground_speed_mps = 0.0f;          ///< GROUND_SPEED, m/s
  bool ground_speed_valid = false;
};

/// One period's measurements as the stages use them. An *_ok flag of false
/// means the input is missing, not configured (inputs.*), not finite, beyond
/// its bound (input_limits.hpp) or excluded as implausible; after the
/// plausibility stage its value reads 0. The accelerations and the yaw rate
/// still carry the sensor offsets (the offset stage removes them).
struct Signals {
  std::uint64_t time_us = 0;          ///< tick time, monotonic, us
  float yaw_rate_radps = 0.0f;        ///< measured yaw rate, rad/s
  bool yaw_rate_ok = false;
  float lat_accel_mps2 = 0.0f;        ///< measured lateral acceleration, m/s^2
  bool lat_accel_ok = false;
  float long_accel_mps2 = 0.0f;       ///< measured longitudinal acceleration, m/s^2
  bool long_accel_ok = false;
  float delta_rad = 0.0f;             ///< front road-wheel angle, rad
  bool steering_ok = false;
  float wheel_speed_radps[4] = {};    ///< wheel angular speeds, rad/s
  bool wheel_speed_ok[4] = {};
  float motor_current_a[4] = {};      ///< q-axis motor currents, A
  bool motor_current_ok[4] = {};
  float ground_speed_mps = 0.0f;      ///< GROUND_SPEED, m/s
  bool ground_speed_ok = false;
  std::uint16_t excluded_inputs = 0;  ///< the plausibility stage's ExcludedInput bits (plausibility.hpp)
};

/// cos and sin of an angle, 1.
struct SinCos {
  float c = 1.0f;
  float s = 0.0f;
};

/// cos and sin of a steering angle, computed once a period (set) for the
/// stages that turn the front wheels' forces and speeds (libm calls of about
/// 25 instructions each on the host, 55 on the ECU), and read back (of) for
/// that very angle: the held values when the angle has the same bits, else
/// std::cos and std::sin of the angle asked for. So of() is bit-identical to
/// calling std::cos and std::sin, also for a holder built without set() (a
/// test's): the empty holder is NaN throughout, and a NaN angle gives NaN.
struct SteeringTrig {
  float delta_rad = std::numeric_limits<float>::quiet_NaN();  ///< the angle held, rad
  SinCos held{std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::quiet_NaN()};
  void set(float angle_rad) {
    delta_rad = angle_rad;
    held = SinCos{std::cos(angle_rad), std::sin(angle_rad)};
  }
  SinCos of(float angle_rad) const {
    std::uint32_t a = 0u, b = 0u;
    std::memcpy(&a, &angle_rad, sizeof a);
    std::memcpy(&b, &delta_rad, sizeof b);
    if (a == b) return held;
    return SinCos{std::cos(angle_rad), std::sin(angle_rad)};
  }
};

/// What the stages of one period derive from the Signals, each stage filling
/// its part in order (offsets, then loads and forces, then speed). The later
/// stages (speed, the observer) read it by const reference beside the
/// Signals: their inputs are these two and a few stage-specific values.
struct StageValues {
  float yaw_rate_radps = 0.0f;   ///< gamma, offset removed (0 when not ok), rad/s
  float lat_accel_mps2 = 0.0f;   ///< a_y, offset removed (0 when not ok), m/s^2
  float long_accel_mps2 = 0.0f;  ///< a_x, offset removed (0 when not ok), m/s^2
  float fz_n[4] = {};            ///< vertical load per wheel, N
  float fx_n[4] = {};            ///< driving force per wheel, N
  float yaw_moment_nm = 0.0f;    ///< direct yaw moment of the F_x, N m
  float speed_mps = 0.0f;        ///< the speed estimate of this period, m/s
  bool speed_ok = false;         ///< a speed source exists
  bool beta_observable = false;  ///< speed, yaw rate, a_y and steering usable, v >= observer.min_speed
  /// cos and sin of the period's steering angle, set once (Estimator::step;
  /// six pairs of calls a period before).
  SteeringTrig steer_trig;
};

/// The validation stage: the values of in, each flagged ok only if the
/// vehicle has the input (p.inputs.*), its *_valid flag is set, and it is
/// finite and within its bound of input_limits.hpp. Values are copied
/// unchanged (the plausibility stage still sees the raw value of a rejected
/// input); excluded_inputs is 0.
Signals validate_inputs(const EstimatorInputs& in, const Params& p);

/// The values of the inputs that are not ok set to 0 (the end of the
/// plausibility stage: no stage reads a rejected value).
void zero_rejected(Signals& s);

}  // namespace betamu::core
