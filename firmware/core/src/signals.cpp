#include "betamu/core/signals.hpp"

#include "betamu/core/input_limits.hpp"
#include "betamu/core/math.hpp"

namespace betamu::core {

Signals validate_inputs(const EstimatorInputs& in, const Params& p) {
  Signals s;
  s.time_us = in.time_us;
  s.yaw_rate_radps = in.yaw_rate_radps;
  s.yaw_rate_ok = in.yaw_rate_valid && usable(in.yaw_rate_radps, kYawRateMax_radps);
  s.lat_accel_mps2 = in.lat_accel_mps2;
  s.lat_accel_ok = in.lat_accel_valid && usable(in.lat_accel_mps2, kAccelMax_mps2);
  s.long_accel_mps2 = in.long_accel_mps2;
  s.long_accel_ok = in.long_accel_valid && usable(in.long_accel_mps2, kAccelMax_mps2);
  s.delta_rad = in.road_wheel_angle_rad;
  s.steering_ok = in.steering_valid && usable(in.road_wheel_angle_rad, kRoadWheelMax_rad);
  for (int i = 0; i < 4; ++i) {
    s.wheel_speed_radps[i] = in.wheel_speed_radps[i];
    s.wheel_speed_ok[i] = p.inputs.wheel_speeds && in.wheel_speed_valid[i] &&
                          usable(in.wheel_speed_radps[i], kWheelSpeedMax_radps);
    s.motor_current_a[i] = in.motor_current_a[i];
    s.motor_current_ok[i] = wheel_motor_current_sent(p.inputs, i) && in.motor_current_valid[i] &&
                            usable(in.motor_current_a[i], kCurrentMax_a);
  }
  s.ground_speed_mps = in.ground_speed_mps;
  s.ground_speed_ok = p.inputs.ground_speed && in.ground_speed_valid &&
                      usable(in.ground_speed_mps, kGroundSpeedMax_mps);
  return s;
}

void zero_rejected(Signals& s) {
  auto zero = [](float& x, bool ok) { x = ok ? x : 0.0f; };
  zero(s.yaw_rate_radps, s.yaw_rate_ok);
  zero(s.lat_accel_mps2, s.lat_accel_ok);
  zero(s.long_accel_mps2, s.long_accel_ok);
  zero(s.delta_rad, s.steering_ok);
  for (int i = 0; i < 4; ++i) {
    zero(s.wheel_speed_radps[i], s.wheel_speed_ok[i]);
    zero(s.motor_current_a[i], s.motor_current_ok[i]);
  }
  zero(s.ground_speed_mps, s.ground_speed_ok);
}

}  // namespace betamu::core
