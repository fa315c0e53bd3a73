// Sensor offset estimation: yaw rate, lateral and longitudinal acceleration.
//
// At standstill (every valid wheel and, if fitted, GROUND_SPEED at rest for
// 0.5 s) the true yaw rate and accelerations are 0 on a flat road: the
// offsets follow the measurements: a running mean over the first
// offset_standstill_tau seconds of standstill, then a first-order filter
// with that time constant.
// While driving straight (small steering angle, small measured yaw rate and
// lateral acceleration, v > 5 m/s, for 1 s) the true yaw rate is the
// kinematic v delta / L and a_y is v times it: the yaw-rate and lateral
// offsets follow with observer.offset_driving_tau. The offsets are bounded to
// +-0.1 rad/s and +-1 m/s^2.
#pragma once

#include "betamu/params.hpp"

namespace betamu::core {

struct OffsetInputs {
  float yaw_rate_radps = 0.0f;
  bool yaw_rate_valid = false;
  float lat_accel_mps2 = 0.0f;
  bool lat_accel_valid = false;
  float long_accel_mps2 = 0.0f;
  bool long_accel_valid = false;
  float delta_rad = 0.0f;
  bool steering_valid = false;
  float wheel_speed_radps[4] = {};
  bool wheel_speed_valid[4] = {};
  float ground_speed_mps = 0.0f;
  bool ground_speed_valid = false;
  float speed_mps = 0.0f;     ///< the speed estimate
  bool speed_valid = false;
};

class OffsetEstimator {
 public:
  void init(const Params& p, float dt_s);
  void reset();
  void step(const OffsetInputs& in);
  float yaw_rate_offset_radps() const { return enabled_ ? b_gamma_ : 0.0f; }
  float lat_accel_offset_mps2() const { return enabled_ ? b_ay_ : 0.0f; }
  float long_accel_offset_mps2() const { return enabled_ ? b_ax_ : 0.0f; }
  bool standstill() const { return standstill_; }

 private:
  Params p_ = default_params();
  bool enabled_ = true;
  float dt_ = 0.01f;
  float k_stand_ = 0.01f, k_drive_ = 0.0003f;
  float b_gamma_ = 0.0f, b_ay_ = 0.0f, b_ax_ = 0.0f;
  float still_s_ = 0.0f, straight_s_ = 0.0f;
  bool standstill_ = false;
  int n_stand_ = 0;  ///< standstill samples since reset (running-mean start)
};

}  // namespace betamu::core
