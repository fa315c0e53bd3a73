// Vehicle speed estimate: GROUND_SPEED when it is valid; otherwise the wheel
// speeds (each turned into a CG speed with the yaw rate and steering angle)
// blended with integrated LongAccel. The reference wheel is chosen by the
// drive torque: under traction the slowest wheel (a spinning wheel is fast),
// under braking the fastest (a locked wheel is slow), when coasting the median.
// While the reference disagrees with integrated acceleration in the direction
// slip would cause (all wheels slipping) the speed follows the acceleration
// and the wheels pull only slowly (observer.speed_slip_tau). Each wheel's
// speed is first corrected by the slip its torque makes on the linear slope
// of the tire (rho / tire.longitudinal_stiffness, at most 5 %): without it the
// reference wheel's few 0.001 of slip under moderate traction went into the
// speed, and the mu identification read the slip that much low.
#pragma once

#include "betamu/core/signals.hpp"
#include "betamu/params.hpp"

namespace betamu::core {

/// Drive force / weight above which the wheels are not a speed reference
/// (even the least slipping wheel slips by the percent the mu identification
/// measures), 1. Below it four agreeing wheels are the speed.
inline constexpr float kSlipForceShare = 0.08f;
/// Longest time the speed follows integrated LongAccel against the wheels
/// (T_lock, docs/observer.md "Vehicle speed"), s.
inline constexpr float kSpeedLockMax_s = 2.0f;

class SpeedEstimator {
 public:
  /// p is referenced, not copied: it must outlive this object (the
  /// estimator's one parameter set; a temporary is refused).
  void init(const Params& p, float dt_s);
  void init(const Params&& p, float dt_s) = delete;
  void reset();
  /// One period on the validated signals (signals.hpp; wheel speeds,
  /// GROUND_SPEED, steering, and the motor currents as K_t i) and this
  /// period's stage values so far (d: the offset-removed yaw rate and a_x,
  /// the wheel loads for the slope-slip correction of a wheel whose torque
  /// is known). lateral_speed_mps: the v_y estimate (v beta_hat) for
  /// a_x = dv_x/dt - v_y r, m/s.
  void step(const Signals& s, const StageValues& d, float lateral_speed_mps);
  float speed_mps() const { return v_; }
  bool valid() const { return valid_; }
  bool from_ground() const { return from_ground_; }
  /// The wheels slip: the estimate is following integrated acceleration.
  bool wheels_slipping() const { return slipping_; }

 private:
  /// The wheels' evidence of one period: each valid wheel's CG speed and the
  /// reference chosen among them by the drive torque.
  struct WheelReference {
    float cand[4] = {};     ///< CG speeds of the valid wheels, ascending, m/s
    int n = 0;              ///< how many
    float drive_nm = 0.0f;  ///< sum of the known wheel torques, N m
    float median = 0.0f;    ///< median of cand, m/s
    float dir = 0.0f;       ///< direction of travel, +-1 (0 at rest)
    float drive_n = 0.0f;   ///< drive force in the direction of travel, N
    int mode = 0;           ///< 1 traction, -1 braking, 0 coasting (2 % of the weight)
    float ref = 0.0f;       ///< the reference speed, m/s
  };
  /// Fills cand, n and drive_nm from the valid wheels (slope-slip corrected).
  void wheel_cg_speeds(const Signals& s, const StageValues& d, float r_radps, float delta_rad,
                       float vy_mps, WheelReference& w) const;
  /// Fills median, dir, drive_n, mode and ref.
  void choose_reference(WheelReference& w) const;
  /// The gain pulling the integrated speed toward the reference (error e,
  /// tolerance tol, m/s); updates the lock time and slipping_.
  float pull_gain(const WheelReference& w, bool ax_ok, float e_mps, float tol_mps);

  const Params* p_ = nullptr;  ///< the parameters given to init (not owned, never written)
  float dt_ = 0.01f;
  float k_fast_ = 0.1f, k_slow_ = 0.003f;
  float v_ = 0.0f;
  bool init_ = false;
  bool valid_ = false;
  bool from_ground_ = false;
  bool slipping_ = false;
  float acc_prev_ = 0.0f;  ///< last period's a_x + v_y r, m/s^2
  bool acc_ok_ = false;    ///< it was valid
  float lock_s_ = 0.0f;    ///< time the wheels have disagreed beyond the tolerance, s
};

/// Ground speed of wheel i's centre along its heading, m/s, for the CG speed
/// v_mps, lateral speed v_y, yaw rate and steering angle: the reference of
/// the slip ratio.
float wheel_ground_speed(const Params& p, int i, float v_mps, float vy_mps, float yaw_rate_radps,
                         float delta_rad);
/// The same with cos and sin of the steering angle given.
float wheel_ground_speed(const Params& p, int i, float v_mps, float vy_mps, float yaw_rate_radps,
                         SinCos delta);

}  // namespace betamu::core
