// The estimation core's top-level interface: physical inputs with their
// validity in, beta and mu with their flags out. No I/O, no heap,
// single-precision float, fixed-size Eigen inside. The control task
// (firmware/task) feeds it from CAN; tests feed it directly.
//
// Wheel order everywhere: 0 FL, 1 FR, 2 RL, 3 RR. Signs: ISO 8855.
#pragma once

#include <cstdint>

#include "betamu/params.hpp"

namespace betamu::core {

inline constexpr int kFL = 0;
inline constexpr int kFR = 1;
inline constexpr int kRL = 2;
inline constexpr int kRR = 3;

/// One control period's inputs, already validated by the receive checks.
/// A *_valid flag of false means "do not use the value" (missing, stale beyond
/// 100 ms, Valid bit 0, or an input the vehicle does not have).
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

/// One control period's outputs. Every float is finite, always.
struct EstimatorOutputs {
  float beta_rad = 0.0f;              ///< body slip angle estimate, rad
  float yaw_rate_est_radps = 0.0f;    ///< observer's yaw rate, rad/s
  float alpha_front_rad = 0.0f;       ///< front axle slip angle, rad
  float alpha_rear_rad = 0.0f;        ///< rear axle slip angle, rad
  float mu = 0.0f;                    ///< peak friction the observer uses, 1
  float mu_confidence = 0.0f;         ///< 0..1
  float speed_mps = 0.0f;             ///< longitudinal speed used, m/s (negative reversing)
  float yaw_moment_nm = 0.0f;         ///< direct yaw moment N from the wheel forces, N m
  float fx_n[4] = {};                 ///< driving force per wheel, N
  float fz_n[4] = {};                 ///< vertical load per wheel, N
  bool beta_valid = false;            ///< BetaValid
  bool mu_identified = false;         ///< MuIdentified
  bool tire_saturation = false;       ///< TireSaturation
  bool numeric_guard = false;         ///< a state or output had to be clamped (FaultCode 6)
  bool speed_valid = false;           ///< a usable speed source exists
  bool speed_from_ground = false;     ///< speed came from GROUND_SPEED
};

/// PLACEHOLDER until the estimation core lands (issue 3): publishes mu_default,
/// zero beta and never BetaValid. The public interface below is the contract
/// the control task relies on.
class Estimator {
 public:
  /// (Re)initialises from parameters; no heap use after this.
  void init(const Params& p) {
    params_ = p;
    reset();
  }
  /// Re-initialises the states, keeps the parameters.
  void reset() {}
  /// One control period.
  void step(const EstimatorInputs& in, EstimatorOutputs& out) {
    (void)in;
    out = EstimatorOutputs{};
    out.mu = params_.tire.mu_default;
  }

 private:
  Params params_ = default_params();
};

}  // namespace betamu::core
