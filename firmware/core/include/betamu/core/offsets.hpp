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

#include "betamu/core/signals.hpp"
#include "betamu/params.hpp"

namespace betamu::core {

class OffsetEstimator {
 public:
  void init(const Params& p, float dt_s);
  void reset();
  /// One period on the validated signals (signals.hpp) and the previous
  /// period's speed estimate (m/s, whether it is valid).
  void step(const Signals& in, float speed_mps, bool speed_valid);
  float yaw_rate_offset_radps() const { return enabled_ ? b_gamma_ : 0.0f; }
  float lat_accel_offset_mps2() const { return enabled_ ? b_ay_ : 0.0f; }
  float long_accel_offset_mps2() const { return enabled_ ? b_ax_ : 0.0f; }
  bool standstill() const { return standstill_; }

 private:
  float wheelbase_m_ = 0.0f;  ///< l_f + l_r (the kinematic yaw rate while driving straight), m
  bool enabled_ = true;
  float dt_ = 0.01f;
  float k_stand_ = 0.01f, k_drive_ = 0.0003f;
  float b_gamma_ = 0.0f, b_ay_ = 0.0f, b_ax_ = 0.0f;
  float still_s_ = 0.0f, straight_s_ = 0.0f;
  bool standstill_ = false;
  int n_stand_ = 0;  ///< standstill samples since reset (running-mean start)
};

}  // namespace betamu::core
