// A deterministic synthetic drive for the ECU self-test and benchmark: a
// linear single-track (bicycle) model of the compiled-in vehicle at constant
// speed with a sinusoidal steering input, plus small deterministic sensor
// noise. Single precision, no libm calls (the sine comes from a rotation
// recurrence), so the stimulus itself links no double-precision helpers.
#pragma once

#include <cstdint>

#include "betamu/core/estimator.hpp"
#include "betamu/params.hpp"

namespace betamu::ecu {

struct DriveTruth {
  float beta_rad = 0.0f;          ///< true body slip angle, rad
  float yaw_rate_radps = 0.0f;    ///< true yaw rate, rad/s
  float lat_accel_mps2 = 0.0f;    ///< true lateral acceleration, m/s^2
  float road_wheel_angle_rad = 0.0f;  ///< front road-wheel angle, rad
};

class SyntheticDrive {
 public:
  /// speed_mps: constant forward speed; steer_amplitude_rad: road-wheel angle
  /// amplitude; steer_period_s: period of the sine.
  SyntheticDrive(const Params& p, float speed_mps, float steer_amplitude_rad, float steer_period_s);

  /// Advances the truth by one control period and fills the sensor values of
  /// `in` (all valid; time_us = k * period).
  void next(core::EstimatorInputs& in);

  const DriveTruth& truth() const { return truth_; }

 private:
  float noise(float amplitude);
  const Params& p_;
  float v_mps_;
  float amp_rad_;
  float cos_step_ = 1.0f;  ///< rotation of the steering phasor per sub-step
  float sin_step_ = 0.0f;
  float phase_c_ = 1.0f;   ///< steering phasor (cos, sin)
  float phase_s_ = 0.0f;
  std::uint32_t seed_ = 12345u;
  std::uint64_t time_us_ = 0;
  std::uint32_t period_us_ = 10000u;
  DriveTruth truth_;
};

}  // namespace betamu::ecu
