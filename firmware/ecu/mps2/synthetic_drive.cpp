#include "synthetic_drive.hpp"

namespace betamu::ecu {
namespace {

constexpr float kTwoPi = 6.28318530718f;
constexpr std::uint32_t kSubsteps = 10u;  ///< Euler sub-steps of the truth per period

}  // namespace

SyntheticDrive::SyntheticDrive(const Params& p, float speed_mps, float steer_amplitude_rad,
                               float steer_period_s)
    : p_(p), v_mps_(speed_mps), amp_rad_(steer_amplitude_rad) {
  period_us_ = p.observer.period_ms * 1000u;
  const float dt_s = static_cast<float>(period_us_) * 1.0e-6f / static_cast<float>(kSubsteps);
  const float x = kTwoPi * dt_s / steer_period_s;  // small angle per sub-step, rad
  const float x2 = x * x;
  cos_step_ = 1.0f - x2 / 2.0f + x2 * x2 / 24.0f;
  sin_step_ = x * (1.0f - x2 / 6.0f + x2 * x2 / 120.0f);
}

float SyntheticDrive::noise(float amplitude) {
  // LCG (Numerical Recipes constants); uniform in [-amplitude, amplitude).
  seed_ = seed_ * 1664525u + 1013904223u;
  const float u = static_cast<float>(seed_ >> 8) * (1.0f / 16777216.0f);
  return amplitude * (2.0f * u - 1.0f);
}

void SyntheticDrive::next(core::EstimatorInputs& in) {
  // Linear single track, axle cornering stiffness = 2 * per-tire C (ISO 8855):
  //   alpha_f = delta - beta - l_f r / v,  alpha_r = -beta + l_r r / v
  //   m v (beta' + r) = F_yf + F_yr,        I_z r' = l_f F_yf - l_r F_yr
  const float m = p_.vehicle.mass_kg;
  const float iz = p_.vehicle.yaw_inertia_kgm2;
  const float lf = p_.vehicle.cg_to_front_axle_m;
  const float lr = p_.vehicle.cg_to_rear_axle_m;
  const float cf = 2.0f * p_.tire.cornering_stiffness_front_n_per_rad;
  const float cr = 2.0f * p_.tire.cornering_stiffness_rear_n_per_rad;
  const float v = v_mps_;
  const float dt_s = static_cast<float>(period_us_) * 1.0e-6f / static_cast<float>(kSubsteps);
  for (std::uint32_t i = 0; i < kSubsteps; ++i) {
    const float c = phase_c_ * cos_step_ - phase_s_ * sin_step_;
    const float s = phase_s_ * cos_step_ + phase_c_ * sin_step_;
    const float norm = 0.5f * (3.0f - (c * c + s * s));  // keeps |phasor| at 1
    phase_c_ = c * norm;
    phase_s_ = s * norm;
    const float delta = amp_rad_ * phase_s_;
    const float alpha_f = delta - truth_.beta_rad - lf * truth_.yaw_rate_radps / v;
    const float alpha_r = -truth_.beta_rad + lr * truth_.yaw_rate_radps / v;
    const float fyf = cf * alpha_f;
    const float fyr = cr * alpha_r;
    const float beta_dot = (fyf + fyr) / (m * v) - truth_.yaw_rate_radps;
    const float r_dot = (lf * fyf - lr * fyr) / iz;
    truth_.lat_accel_mps2 = (fyf + fyr) / m;
    truth_.beta_rad += beta_dot * dt_s;
    truth_.yaw_rate_radps += r_dot * dt_s;
    truth_.road_wheel_angle_rad = delta;
  }

  time_us_ += period_us_;
  in = core::EstimatorInputs{};
  in.time_us = time_us_;
  in.yaw_rate_radps = truth_.yaw_rate_radps + noise(0.002f);
  in.yaw_rate_valid = true;
  in.lat_accel_mps2 = truth_.lat_accel_mps2 + noise(0.05f);
  in.lat_accel_valid = true;
  in.long_accel_mps2 = noise(0.05f);
  in.long_accel_valid = true;
  in.road_wheel_angle_rad = truth_.road_wheel_angle_rad;
  in.steering_valid = true;
  for (int w = 0; w < 4; ++w) {
    // Each wheel rolls at its own speed in the turn, v - r y (y its lateral
    // position, + left): the plausibility checks compare the gyro with the
    // axles' speed differences (docs/plausibility.md).
    const float track = w < 2 ? p_.vehicle.track_front_m : p_.vehicle.track_rear_m;
    const float y = (w == 0 || w == 2) ? 0.5f * track : -0.5f * track;
    const float wheel_radps = (v - truth_.yaw_rate_radps * y) / p_.wheel.radius_m;
    in.wheel_speed_radps[w] = wheel_radps + noise(0.05f);
    in.wheel_speed_valid[w] = p_.inputs.wheel_speeds;
    in.motor_current_a[w] = 5.0f + noise(0.5f);
    in.motor_current_valid[w] = wheel_motor_current_sent(p_.inputs, w);
  }
  in.ground_speed_mps = v;
  in.ground_speed_valid = p_.inputs.ground_speed;
}

}  // namespace betamu::ecu
