#include "betamu/core/speed.hpp"

#include <cmath>

#include "betamu/core/drive_force.hpp"
#include "betamu/core/input_limits.hpp"
#include "betamu/core/math.hpp"

namespace betamu::core {
namespace {

constexpr float kSlopeSlipMax = 0.05f;   ///< bound on the slope-slip correction of a wheel speed, 1

float wheel_y(const Params& p, int i) {
  const float t = i < 2 ? p.vehicle.track_front_m : p.vehicle.track_rear_m;
  return (i == 0 || i == 2) ? 0.5f * t : -0.5f * t;
}
}  // namespace

float wheel_ground_speed(const Params& p, int i, float v, float vy, float r, float delta) {
  return wheel_ground_speed(p, i, v, vy, r, SinCos{std::cos(delta), std::sin(delta)});
}

float wheel_ground_speed(const Params& p, int i, float v, float vy, float r, SinCos delta) {
  const float y = wheel_y(p, i);
  const float vx_w = v - r * y;
  if (i >= 2) {
    return vx_w;
  }
  const float vy_w = vy + r * p.vehicle.cg_to_front_axle_m;
  return vx_w * delta.c + vy_w * delta.s;
}

void SpeedEstimator::init(const Params& p, float dt_s) {
  p_ = &p;
  dt_ = dt_s;
  k_fast_ = tau_coeff(p.observer.speed_wheel_tau_s, dt_s);
  k_slow_ = tau_coeff(p.observer.speed_slip_tau_s, dt_s);
  reset();
}

void SpeedEstimator::reset() {
  v_ = 0.0f;
  init_ = false;
  valid_ = false;
  from_ground_ = false;
  slipping_ = false;
  acc_prev_ = 0.0f;
  acc_ok_ = false;
  lock_s_ = 0.0f;
}

void SpeedEstimator::step(const Signals& s, const StageValues& d, float lateral_speed_mps) {
  // The Signals are validated (signals.hpp: configured, flagged valid,
  // finite, within input_limits.hpp). The range checks here are on what the
  // stages derived: the offset-corrected gamma and a_x and the v_y estimate.
  const bool ax_ok = s.long_accel_ok && usable(d.long_accel_mps2, kAccelMax_mps2);
  const bool r_ok = s.yaw_rate_ok && usable(d.yaw_rate_radps, kYawRateMax_radps);
  const float r = r_ok ? d.yaw_rate_radps : 0.0f;
  const float delta = s.steering_ok ? s.delta_rad : 0.0f;
  const float vy = usable(lateral_speed_mps, kLateralSpeedMax_mps) ? lateral_speed_mps : 0.0f;
  slipping_ = false;
  const float acc = ax_ok ? d.long_accel_mps2 + vy * r : 0.0f;  // dv_x/dt, m/s^2
  const float acc_before = acc_ok_ ? acc_prev_ : acc;
  acc_prev_ = acc;
  acc_ok_ = ax_ok;

  if (s.ground_speed_ok) {
    v_ = s.ground_speed_mps;
    init_ = true;
    valid_ = true;
    from_ground_ = true;
    return;
  }
  from_ground_ = false;

  WheelReference w;
  wheel_cg_speeds(s, d, r, delta, vy, w);
  if (w.n == 0) {
    valid_ = false;
    init_ = false;
    lock_s_ = 0.0f;
    return;
  }
  choose_reference(w);
  if (!init_) {
    v_ = w.ref;
    init_ = true;
    valid_ = true;
    return;
  }
  // Trapezoidal: every input is the value at the same instant (the control
  // task's alignment), so the integral over the period is the mean of its
  // two ends. Forward Euler led the wheels by half a period (0.014 m/s at
  // 2.85 m/s^2, 7 % of a 0.02 traction slip).
  const float pred = ax_ok ? v_ + 0.5f * (acc + acc_before) * dt_ : v_;
  const float e = w.ref - pred;
  const float tol = 0.3f + 0.03f * absf(pred);
  const float k = pull_gain(w, ax_ok, e, tol);
  v_ = pred + k * e;
  valid_ = true;
}

void SpeedEstimator::wheel_cg_speeds(const Signals& s, const StageValues& d, float r, float delta,
                                     float vy, WheelReference& w) const {
  // CG speeds from the valid wheels.
  float* cand = w.cand;
  int& n = w.n;
  float& drive_nm = w.drive_nm;
  // cos and sin of the steering angle: the period's (StageValues), once for
  // both front wheels.
  const SinCos trig = d.steer_trig.of(delta);
  const float cd = maxf(trig.c, 0.5f);
  const float sd = trig.s;
  for (int i = 0; i < 4; ++i) {
    if (!s.wheel_speed_ok[i]) {
      continue;
    }
    // K_t i, and the load for the slope-slip correction, where the motor current is known.
    const float torque_nm =
        s.motor_current_ok[i] ? p_->wheel.motor_torque_constant_nm_per_a * s.motor_current_a[i] : 0.0f;
    const float load_n = s.motor_current_ok[i] ? d.fz_n[i] : 0.0f;
    float vw = s.wheel_speed_radps[i] * p_->wheel.radius_m;
    // The slip of the tire's linear slope for this wheel's torque: the
    // wheel's ground speed is r omega (1 - s) driving, r omega / (1 - |s|)
    // braking (the slip ratio's definition: (r omega - V) / max(r omega, V)),
    // s = rho / k. A wheel whose torque is unknown gets no correction (load 0).
    if (usable(torque_nm, kWheelTorqueMax_nm) && load_n > 1.0f && p_->tire.longitudinal_stiffness > 0.0f) {
      const float rho =
          torque_nm / (p_->wheel.radius_m * load_n) - rolling_resistance_share(*p_, s.wheel_speed_radps[i]);
      const float slip = clampf(rho / p_->tire.longitudinal_stiffness, -kSlopeSlipMax, kSlopeSlipMax);
      const float drive = s.wheel_speed_radps[i] >= 0.0f ? slip : -slip;  // > 0: driving
      vw = drive >= 0.0f ? vw * (1.0f - drive) : vw / (1.0f + drive);
    }
    const float y = wheel_y(*p_, i);
    float v_i;
    if (i < 2) {
      // v_w = (v - r y) cos d + (v_y + r lf) sin d  ->  v
      v_i = (vw - (vy + r * p_->vehicle.cg_to_front_axle_m) * sd) / cd + r * y;
    } else {
      v_i = vw + r * y;
    }
    // insertion sort (n <= 4)
    int k = n;
    while (k > 0 && cand[k - 1] > v_i) {
      cand[k] = cand[k - 1];
      --k;
    }
    cand[k] = v_i;
    ++n;
    if (usable(torque_nm, kWheelTorqueMax_nm)) {
      drive_nm += torque_nm;
    }
  }
}

void SpeedEstimator::choose_reference(WheelReference& w) const {
  const float* cand = w.cand;
  const int n = w.n;
  const float median = (n % 2 == 1) ? cand[n / 2] : 0.5f * (cand[n / 2 - 1] + cand[n / 2]);
  float dir = signf(median);
  if (absf(median) < 0.1f && init_) {
    dir = signf(v_);
  }
  // Drive force threshold: 2 % of the weight.
  const float drive_n = dir * w.drive_nm / p_->wheel.radius_m;
  const float thr = 0.02f * p_->vehicle.mass_kg * kGravity_mps2;
  const int mode = drive_n > thr ? 1 : (drive_n < -thr ? -1 : 0);
  float ref = median;
  if (mode == 1) {
    ref = dir > 0.0f ? cand[0] : cand[n - 1];  // least |v| under traction
  } else if (mode == -1) {
    ref = dir > 0.0f ? cand[n - 1] : cand[0];  // most |v| under braking
  }
  w.median = median;
  w.dir = dir;
  w.drive_n = drive_n;
  w.mode = mode;
  w.ref = ref;
}

float SpeedEstimator::pull_gain(const WheelReference& w, bool ax_ok, float e, float tol) {
  const float* cand = w.cand;
  const int n = w.n;
  const float median = w.median;
  const float dir = w.dir;
  const float drive_n = w.drive_n;
  const int mode = w.mode;
  // Four wheels that agree with each other and carry less than the slip
  // threshold's drive force are the speed: nothing but a wrong integration
  // (a LongAccel spike, a wrong start) can disagree with them, and locking
  // them out kept a wrong speed for speed_slip_tau (100 s).
  const bool four_agree = n == 4 && cand[3] - cand[0] <= 0.3f + 0.03f * absf(median);
  const bool free_rolling = absf(drive_n) <= kSlipForceShare * p_->vehicle.mass_kg * kGravity_mps2;
  float k = k_fast_;
  bool slow = false;
  // Strong traction or braking on every driven wheel: even the least
  // slipping wheel slips by the percent that the mu identification has to
  // measure, and a reference inside the tolerance would carry it into the
  // speed. Above kSlipForceShare of the weight the speed follows the
  // integrated LongAccel and the wheels pull only with speed_slip_tau (the
  // error is then bounded by the tolerance: beyond it T_lock applies).
  const bool strong = ax_ok && mode != 0 &&
                      absf(drive_n) > kSlipForceShare * p_->vehicle.mass_kg * kGravity_mps2;
  if (ax_ok && absf(e) > tol && !(four_agree && free_rolling)) {
    const bool toward_slip = (mode == 1 && dir * e > 0.0f) || (mode == -1 && dir * e < 0.0f) ||
                             mode == 0;
    // The wheels disagree beyond the slip tolerance: follow the integration
    // for at most kSpeedLockMax_s (T_lock), then the reference wheel again
    // (a real slip phase that long is rare; a wrong integration is not).
    if (toward_slip) {
      lock_s_ = minf(lock_s_ + dt_, 100.0f);
      slow = lock_s_ < kSpeedLockMax_s;
    } else {
      lock_s_ = 0.0f;
    }
  } else if (!strong) {
    // The reference agrees and nothing forces the integration: the lock
    // time starts again. (Under strong traction inside the tolerance it
    // holds: a drifting integration pulled back after T_lock must not earn
    // another T_lock.)
    lock_s_ = 0.0f;
  }
  if (strong && absf(e) <= tol) {
    slow = true;
  }
  if (slow) {
    k = k_slow_;
    slipping_ = true;
  }
  if (!ax_ok) {
    k = maxf(k_fast_, 0.5f);
  }
  return k;
}

}  // namespace betamu::core
