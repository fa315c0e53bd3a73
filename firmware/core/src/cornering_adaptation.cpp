#include "betamu/core/cornering_adaptation.hpp"

#include <cmath>

#include "betamu/core/loads.hpp"
#include "betamu/core/math.hpp"
#include "betamu/core/tire.hpp"

namespace betamu::core {
namespace {
constexpr float kMinAy_mps2 = 1.0f;        ///< below: dalpha is noise, m/s^2
constexpr float kMaxUtilisation = 0.5f;    ///< above |a_y| / (mu g): the linear-range assumption fails, 1
constexpr float kMaxYawAccel_radps2 = 0.1f;  ///< quasi-steady only, rad/s^2
constexpr float kMaxDriveShare = 0.1f;     ///< |sum F_x| / (m g) above it: combined slip, 1
constexpr float kMinDalpha_rad = 0.002f;   ///< |alpha_f - alpha_r| floor per sample, rad
constexpr float kMemory_s = 10.0f;         ///< forgetting time constant, s
constexpr float kMinInfo_rad2 = 4.0e-4f;   ///< information before s moves off 1 (100 samples of 0.002 rad), rad^2
constexpr float kScaleMin = 0.5f;
constexpr float kScaleMax = 2.0f;

/// 0 below lo, 1 above hi, linear between.
float ramp(float x, float lo, float hi) { return clampf((x - lo) / (hi - lo), 0.0f, 1.0f); }
}  // namespace

void CorneringAdaptation::init(const Params& p, float dt_s) {
  p_ = p;
  forget_ = 1.0f - tau_coeff(kMemory_s, dt_s);
  reset();
}

void CorneringAdaptation::reset() {
  sxy_ = 0.0f;
  info_ = 0.0f;
  scale_ = 1.0f;
}

bool CorneringAdaptation::step(const LateralMuInput& in, float mu_in_use) {
  if (!in.valid || !p_.observer.cornering_adaptation || p_.observer.model != ObserverModel::Nonlinear) {
    return false;
  }
  const float m = p_.vehicle.mass_kg;
  const float lf = p_.vehicle.cg_to_front_axle_m;
  const float lr = p_.vehicle.cg_to_rear_axle_m;
  const float wb = lf + lr;
  const float v = in.speed_mps;
  if (!(v >= p_.observer.min_speed_mps) || !finite(in.lat_accel_mps2) || !finite(in.yaw_rate_radps) ||
      !finite(in.delta_rad) || !finite(in.yaw_accel_radps2) || !finite(in.yaw_moment_nm)) {
    return false;
  }
  const float mu = clampf(finite(mu_in_use) ? mu_in_use : p_.tire.mu_default, kTireMuMin, kTireMuMax);
  const float ay = absf(in.lat_accel_mps2);
  float fx_sum = 0.0f;
  for (int i = 0; i < 4; ++i) fx_sum += finite(in.fx_n[i]) ? in.fx_n[i] : 1.0e9f;
  const float d = clampf(in.delta_rad, -1.0f, 1.0f);
  const float cd = maxf(std::cos(d), 0.5f);
  const float dalpha = wb * in.yaw_rate_radps / v - d;
  // Each condition is a weight that tapers to 0 over a band rather than a
  // hard gate: a sample near a limit then counts a little instead of all or
  // nothing, so the estimate does not depend on which period a frame falls
  // into (issue 6).
  const float ay_hi = kMaxUtilisation * mu * kGravity_mps2;
  const float w = ramp(ay, kMinAy_mps2, 1.5f * kMinAy_mps2) * (1.0f - ramp(ay, 0.9f * ay_hi, ay_hi)) *
                  (1.0f - ramp(absf(in.yaw_accel_radps2), 0.5f * kMaxYawAccel_radps2, kMaxYawAccel_radps2)) *
                  (1.0f - ramp(absf(fx_sum), 0.5f * kMaxDriveShare * m * kGravity_mps2,
                               kMaxDriveShare * m * kGravity_mps2)) *
                  ramp(absf(dalpha), kMinDalpha_rad, 2.0f * kMinDalpha_rad);
  if (!(w > 0.0f)) {
    return false;
  }
  // Measured axle lateral forces (ISO 8855), as in solve_lateral_mu.
  const float y_meas = m * in.lat_accel_mps2 - (in.fx_n[0] + in.fx_n[1]) * std::sin(d);
  const float mz_meas = p_.vehicle.yaw_inertia_kgm2 * in.yaw_accel_radps2 - in.yaw_moment_nm;
  // Split over the axles, with the front track's moment of the steered
  // wheels' forces (h_f sin(delta) (F_FL - F_FR)): the model shares an
  // axle's force in proportion to the loads (C and the peak both scale with
  // F_z). Without that term the split was 0.2 % off at 0.3 g, which the
  // difference alpha_f - alpha_r (a third of alpha_f) amplifies to 1.5 % in s.
  const float fzf = maxf(in.fz_n[0] + in.fz_n[1], kTireFzMin_n);
  const float share = (in.fz_n[0] - in.fz_n[1]) / fzf;  // (F_FL - F_FR) / (F_FL + F_FR)
  const float kd = 0.5f * p_.vehicle.track_front_m * std::sin(d);
  const float den = (lf + lr) * cd + kd * share;
  if (!(absf(den) > 0.1f)) {
    return false;
  }
  const float f_front = (mz_meas + lr * y_meas) / den;
  const float f_rear = y_meas - cd * f_front;
  // The model's axle slip angles for those forces at the configured C (s = 1).
  float c_ax[2] = {0.0f, 0.0f}, fz_ax[2] = {0.0f, 0.0f}, kx_ax[2] = {0.0f, 0.0f};
  for (int i = 0; i < 4; ++i) {
    const int a = i < 2 ? 0 : 1;
    c_ax[a] += tire_stiffness_at_load(p_, i, in.fz_n[i]);
    fz_ax[a] += in.fz_n[i];
    kx_ax[a] += 0.5f * friction_ellipse_factor(in.fx_n[i], mu, in.fz_n[i]);
  }
  const float af = tire_slip_for_force(p_.tire.law, f_front, c_ax[0], mu, fz_ax[0], kx_ax[0]);
  const float ar = tire_slip_for_force(p_.tire.law, f_rear, c_ax[1], mu, fz_ax[1], kx_ax[1]);
  const float x = af - ar;
  if (!finite(x)) {
    return false;
  }
  sxy_ = forget_ * sxy_ + w * x * dalpha;
  info_ = forget_ * info_ + w * dalpha * dalpha;
  if (info_ >= kMinInfo_rad2) {
    scale_ = clampf(sxy_ / info_, kScaleMin, kScaleMax);
  }
  return true;
}

}  // namespace betamu::core
