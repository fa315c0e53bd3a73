#include "betamu/core/drive_force.hpp"

#include <cmath>

#include "betamu/core/math.hpp"

namespace betamu::core {

void DriveForceObserver::init(const Params& p, float dt_s) {
  kt_ = p.wheel.motor_torque_constant_nm_per_a;
  jw_ = p.wheel.inertia_kgm2;
  r_ = p.wheel.radius_m;
  dt_ = dt_s;
  a_ = lowpass_coeff(p.observer.force_filter_hz, dt_s);
  reset();
}

void DriveForceObserver::reset() {
  for (int i = 0; i < 4; ++i) {
    fx_[i] = 0.0f;
    omega_prev_[i] = 0.0f;
    have_prev_[i] = false;
    valid_[i] = false;
    full_[i] = false;
    settle_[i] = 0;
  }
}

void DriveForceObserver::step(const float current_a[4], const bool current_valid[4],
                              const float omega_radps[4], const bool omega_valid[4]) {
  for (int i = 0; i < 4; ++i) {
    const bool wok = omega_valid[i] && finite(omega_radps[i]);
    float omega_dot = 0.0f;
    bool have_dot = false;
    if (wok && have_prev_[i]) {
      omega_dot = (omega_radps[i] - omega_prev_[i]) / dt_;
      have_dot = true;
    }
    have_prev_[i] = wok;
    if (wok) {
      omega_prev_[i] = omega_radps[i];
    }
    if (!(current_valid[i] && finite(current_a[i]))) {
      fx_[i] = 0.0f;
      valid_[i] = false;
      full_[i] = false;
      settle_[i] = 0;
      continue;
    }
    const float raw = (kt_ * current_a[i] - jw_ * omega_dot) / r_;
    const float x = clampf(raw, -kDriveForceMax_n, kDriveForceMax_n);
    fx_[i] = valid_[i] ? fx_[i] + a_ * (x - fx_[i]) : x;
    valid_[i] = true;
    // A few periods after the wheel acceleration becomes known the filtered
    // force is trusted for identification.
    settle_[i] = have_dot ? (settle_[i] < 100 ? settle_[i] + 1 : settle_[i]) : 0;
    full_[i] = settle_[i] >= 3;
  }
}

float rolling_resistance_share(const Params& p, float wheel_speed_radps) {
  return wheel_speed_radps >= 0.0f ? p.observer.rolling_resistance : -p.observer.rolling_resistance;
}

float direct_yaw_moment_angle(float delta_rad) {
  return finite(delta_rad) ? clampf(delta_rad, -1.0f, 1.0f) : 0.0f;
}

float direct_yaw_moment(const Params& p, const float fx_n[4], float delta_rad) {
  const float d = direct_yaw_moment_angle(delta_rad);
  return direct_yaw_moment(p, fx_n, SinCos{std::cos(d), std::sin(d)});
}

float direct_yaw_moment(const Params& p, const float fx_n[4], SinCos delta) {
  const float c = delta.c;
  const float s = delta.s;
  const float hf = 0.5f * p.vehicle.track_front_m;
  const float hr = 0.5f * p.vehicle.track_rear_m;
  const float lf = p.vehicle.cg_to_front_axle_m;
  // Mz = x F_y - y F_x for each wheel; front wheel force (F cos d, F sin d).
  const float front = (fx_n[1] - fx_n[0]) * hf * c + (fx_n[0] + fx_n[1]) * lf * s;
  const float rear = (fx_n[3] - fx_n[2]) * hr;
  return front + rear;
}

}  // namespace betamu::core
