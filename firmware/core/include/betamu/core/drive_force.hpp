// Driving-force observer per wheel, F_x = LPF[(K_t i - J_w omega_dot) / r],
// and the direct yaw moment N of the four longitudinal forces.
#pragma once

#include "betamu/core/signals.hpp"
#include "betamu/params.hpp"

namespace betamu::core {

inline constexpr float kDriveForceMax_n = 30000.0f;  ///< |F_x| bound per wheel, N

class DriveForceObserver {
 public:
  void init(const Params& p, float dt_s);
  void reset();
  /// One period. A wheel whose current is invalid gives F_x = 0 and is not
  /// valid; a wheel whose speed is invalid uses the torque term alone (valid
  /// for N, not for mu identification: speed_ok false).
  void step(const float current_a[4], const bool current_valid[4], const float omega_radps[4],
            const bool omega_valid[4]);
  float force_n(int i) const { return fx_[i]; }
  /// Force is usable (current valid and filter settled).
  bool valid(int i) const { return valid_[i]; }
  /// Force and wheel acceleration both known (usable for mu identification).
  bool full(int i) const { return full_[i]; }

 private:
  float kt_ = 0.0f, jw_ = 0.0f, r_ = 1.0f, dt_ = 0.01f, a_ = 1.0f;
  float fx_[4] = {};
  float omega_prev_[4] = {};
  bool have_prev_[4] = {};
  bool valid_[4] = {};
  bool full_[4] = {};
  int settle_[4] = {};
};

/// The rolling-resistance share of a wheel's driving force per load, f_r
/// signed with the rotation (observer.rolling_resistance): the motor supplies
/// it but it makes no slip, so the tire's own F_x / F_z is the driving-force
/// share minus this, 1.
float rolling_resistance_share(const Params& p, float wheel_speed_radps);

/// Direct yaw moment N about z (ISO 8855, N m) of the four longitudinal
/// forces (N); the front forces are turned by delta_f (rad).
float direct_yaw_moment(const Params& p, const float fx_n[4], float delta_rad);
/// The angle direct_yaw_moment turns the front forces by: delta_f within
/// [-1, 1] rad, 0 when not finite.
float direct_yaw_moment_angle(float delta_rad);
/// The same with cos and sin of direct_yaw_moment_angle(delta_f) given.
float direct_yaw_moment(const Params& p, const float fx_n[4], SinCos delta);

}  // namespace betamu::core
