#include "betamu/core/mu_identifier.hpp"

#include <cmath>

#include "betamu/core/loads.hpp"
#include "betamu/core/math.hpp"
#include "betamu/core/tire.hpp"

namespace betamu::core {
namespace {
constexpr float kRlsP0 = 0.25f;       ///< initial variance of mu, 1
constexpr float kRlsPMax = 1.0f;      ///< bound on the variance, 1
constexpr float kRlsMaxStep = 0.1f;   ///< largest change of mu per sample, 1
constexpr int kInvertIterations = 16;  ///< bisection steps of a sample's mu (2^-16 of the range)
constexpr std::uint32_t kRlsMinAccepted = 10u;  ///< samples before the value is used
constexpr std::uint64_t kReseedUs = 1000000u;   ///< re-seed the RLS after 1 s without samples
constexpr std::uint64_t kLongBlocksLateralUs = 500000u;
constexpr float kLatForceNoise = 0.007f;  ///< nominal error of the low-passed axle forces, fraction of m g
constexpr int kLatIterations = 4;     ///< Gauss-Newton steps per period
constexpr float kLatMinAy = 1.0f;     ///< no lateral adaptation below this |a_y|, m/s^2
constexpr float kLatRejectS = 0.15f;  ///< the mu in use rejected this long before it is lowered, s
constexpr float kLatRejectLeak = 0.25f;
constexpr float kLatLowerBand = 0.05f; ///< a lateral solution this far below the mu in use lowers it, 1
}  // namespace

float slip_ratio(float wheel_mps, float ground_mps) {
  if (!finite(wheel_mps) || !finite(ground_mps)) {
    return 0.0f;
  }
  const float den = maxf(maxf(absf(wheel_mps), absf(ground_mps)), 1.0f);
  return clampf((wheel_mps - ground_mps) / den, -1.0f, 1.0f);
}

float mu_slip_curve(float slip, float mu, float k, MuSlipCurve curve) {
  const float m = clampf(mu, kMuMin, kMuMax);
  if (curve == MuSlipCurve::Brush) {
    // Brush model with a parabolic pressure distribution and one friction
    // coefficient: full sliding (rho = mu) from t = 1, i.e. slip 3 mu / k.
    const float t = minf(k * absf(slip) / (3.0f * m), 1.0f);
    return signf(slip) * m * t * (3.0f - 3.0f * t + t * t);
  }
  return kTwoOverPi * m * std::atan(kPi * k * slip / (2.0f * m));
}

float mu_slip_sensitivity(float slip, float mu, float k, MuSlipCurve curve) {
  const float m = clampf(mu, kMuMin, kMuMax);
  if (curve == MuSlipCurve::Brush) {
    const float t = minf(k * absf(slip) / (3.0f * m), 1.0f);
    return t * t * (3.0f - 2.0f * t);  // d/dmu [mu f(a/mu)] = f - t f'
  }
  const float z = kPi * k * absf(slip) / (2.0f * m);
  return kTwoOverPi * (std::atan(z) - z / (1.0f + z * z));
}

void MuRls::init(const Params& p) {
  k_ = p.tire.longitudinal_stiffness;
  curve_ = p.observer.mu_id_curve;
  forget_ = p.observer.mu_id_forgetting;
  min_rho_ = p.observer.mu_id_min_rho;
  min_slip_ = p.observer.mu_id_min_slip;
  max_lin_ = p.observer.mu_id_max_linearity;
  reset(p.tire.mu_default);
}

void MuRls::reset(float mu0) {
  mu_ = clampf(finite(mu0) ? mu0 : 0.9f, kMuMin, kMuMax);
  p_ = kRlsP0;
  accepted_ = 0;
}

float MuRls::confidence() const {
  if (accepted_ < kRlsMinAccepted) {
    return 0.0f;
  }
  return clampf(1.0f - p_ / kRlsP0, 0.0f, 1.0f);
}

bool MuRls::excited(float slip, float rho) const {
  if (!finite(slip) || !finite(rho)) {
    return false;
  }
  const float s = absf(slip);
  const float r = absf(rho);
  if (s < min_slip_ || r < min_rho_ || s > 0.9f || r > 2.5f) {
    return false;
  }
  if (slip * rho <= 0.0f) {
    return false;  // force and slip disagree in sign: not on the curve
  }
  // Off the linear slope: the sample carries information on the peak.
  return r <= max_lin_ * k_ * s;
}

bool MuRls::update(float slip, float rho) {
  if (!excited(slip, rho)) {
    return false;
  }
  const float s = absf(slip);
  const float r = absf(rho);
  // The sample's own peak mu: rho = (2/pi) mu atan(pi k s / (2 mu)), and the
  // brush curve, rise monotonically in mu at a fixed slip (towards k s;
  // d rho / d mu = mu_slip_sensitivity > 0), so bisection on
  // [max(rho, mu_min), mu_max] finds it (the gate keeps rho < k s). A single
  // linearised step from the current mu instead crept: d rho/d mu is small
  // below the peak, so a phase started at mu_default 0.9 on a 0.5 road was
  // still at 0.72 after 1.5 s.
  float lo = maxf(r, kMuMin);
  float hi = kMuMax;
  for (int it = 0; it < kInvertIterations; ++it) {
    const float mid = 0.5f * (lo + hi);
    if (mu_slip_curve(s, mid, k_, curve_) < r) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const float mu_s = 0.5f * (lo + hi);
  // Its information is that of the linearised regressor at mu_s.
  const float h = mu_slip_sensitivity(s, mu_s, k_, curve_);  // d rho / d mu
  const float w = h * h;
  const float g = p_ * w / (forget_ + p_ * w);
  const float dmu = clampf(g * (mu_s - mu_), -kRlsMaxStep, kRlsMaxStep);
  mu_ = clampf(mu_ + dmu, kMuMin, kMuMax);
  p_ = minf((p_ - g * p_) / forget_, kRlsPMax);
  if (accepted_ < 0xFFFFFFFFu) {
    ++accepted_;
  }
  return true;
}

LateralMuResult solve_lateral_mu(const Params& p, const LateralMuInput& in) {
  LateralMuResult res;
  if (!in.valid) {
    return res;
  }
  const float m = p.vehicle.mass_kg;
  const float iz = p.vehicle.yaw_inertia_kgm2;
  const float lf = p.vehicle.cg_to_front_axle_m;
  const float lr = p.vehicle.cg_to_rear_axle_m;
  const float wb = lf + lr;
  const float v = maxf(in.speed_mps, 1.0f);
  const float d = clampf(in.delta_rad, -1.0f, 1.0f);
  const float cd = maxf(std::cos(d), 0.5f);
  const float sd = std::sin(d);
  const float fxf = in.fx_n[0] + in.fx_n[1];
  const float hf = 0.5f * p.vehicle.track_front_m;
  // Measured lateral force and yaw moment of the tires' lateral forces
  // (ISO 8855): m a_y - (F_FL + F_FR) sin d and Iz gamma_dot - N.
  const float y_meas = m * in.lat_accel_mps2 - fxf * sd;
  const float mz_meas = iz * in.yaw_accel_radps2 - in.yaw_moment_nm;
  const float dalpha = wb * in.yaw_rate_radps / v - d;  // alpha_f - alpha_r
  const float kf = cd, km = lf * cd;
  const float kd = hf * sd;  // on (F_FL - F_FR)
  const float sigma_f = kLatForceNoise * m * kGravity_mps2;
  // Hypothesis test first: can the mu in use reproduce both forces with some
  // alpha_r? (1-D Gauss-Newton in alpha_r.) The two-unknown system has two
  // solution branches in a corner well below the limit (the true one, and a
  // saturated one with mu near the utilised friction): the data only justify
  // moving mu when they reject the current value.
  {
    const float mu_c = clampf(finite(in.mu_current) ? in.mu_current : in.mu, kMuMin, kMuMax);
    float arc = clampf(in.alpha_rear_rad, -0.5f, 0.5f);
    float rc0 = 0.0f, rc1 = 0.0f;
    for (int it = 0; it <= kLatIterations; ++it) {
      const float afc = arc + dalpha;
      float f[4], t[4];
      for (int i = 0; i < 4; ++i) {
        const float a = i < 2 ? afc : arc;
        const float c = tire_stiffness_at_load(p, i, in.fz_n[i]);
        const float kx = friction_ellipse_factor(in.fx_n[i], mu_c, in.fz_n[i]);
        f[i] = -tire_lateral_force(a, c, mu_c, in.fz_n[i], kx);
        t[i] = -tire_tangent_stiffness(a, c, mu_c, in.fz_n[i], kx);
      }
      rc0 = kf * (f[0] + f[1]) + f[2] + f[3] - y_meas;
      rc1 = (km * (f[0] + f[1]) + kd * (f[0] - f[1]) - lr * (f[2] + f[3]) - mz_meas) / wb;
      if (it == kLatIterations) break;
      const float jc0 = kf * (t[0] + t[1]) + t[2] + t[3];
      const float jc1 = (km * (t[0] + t[1]) + kd * (t[0] - t[1]) - lr * (t[2] + t[3])) / wb;
      const float h = jc0 * jc0 + jc1 * jc1 + 1.0f;
      arc = clampf(arc - clampf((jc0 * rc0 + jc1 * rc1) / h, -0.05f, 0.05f), -0.5f, 0.5f);
    }
    res.current_fits = absf(rc0) < 3.0f * sigma_f && absf(rc1) < 3.0f * sigma_f;
    res.current_residual_n = maxf(absf(rc0), absf(rc1));
  }
  float ar = clampf(in.alpha_rear_rad, -0.5f, 0.5f);
  float mu = clampf(in.mu, kMuMin, kMuMax);
  float j00 = 0.0f, j01 = 0.0f, j10 = 0.0f, j11 = 0.0f, r0 = 0.0f, r1 = 0.0f;
  for (int it = 0; it <= kLatIterations; ++it) {
    const float af = ar + dalpha;
    // Per tire: force F_i = -F(alpha) (ISO), d F_i/d alpha_r, d F_i/d mu.
    float f[4], t[4], s[4];
    for (int i = 0; i < 4; ++i) {
      const float a = i < 2 ? af : ar;
      const float c = tire_stiffness_at_load(p, i, in.fz_n[i]);
      const float kx = friction_ellipse_factor(in.fx_n[i], mu, in.fz_n[i]);
      f[i] = -tire_lateral_force(a, c, mu, in.fz_n[i], kx);
      t[i] = -tire_tangent_stiffness(a, c, mu, in.fz_n[i], kx);
      s[i] = -tire_mu_sensitivity(a, c, mu, in.fz_n[i], kx) * signf(a);
    }
    // Residuals: lateral force (N) and yaw moment / L (N).
    r0 = kf * (f[0] + f[1]) + f[2] + f[3] - y_meas;
    r1 = (km * (f[0] + f[1]) + kd * (f[0] - f[1]) - lr * (f[2] + f[3]) - mz_meas) / wb;
    j00 = kf * (t[0] + t[1]) + t[2] + t[3];
    j01 = kf * (s[0] + s[1]) + s[2] + s[3];
    j10 = (km * (t[0] + t[1]) + kd * (t[0] - t[1]) - lr * (t[2] + t[3])) / wb;
    j11 = (km * (s[0] + s[1]) + kd * (s[0] - s[1]) - lr * (s[2] + s[3])) / wb;
    if (it == kLatIterations) {
      break;
    }
    // Damped Gauss-Newton: (J^T J + eps diag) dx = -J^T r.
    const float h00 = j00 * j00 + j10 * j10;
    const float h01 = j00 * j01 + j10 * j11;
    const float h11 = j01 * j01 + j11 * j11;
    const float g0 = j00 * r0 + j10 * r1;
    const float g1 = j01 * r0 + j11 * r1;
    const float a00 = h00 * (1.0f + 1.0e-4f) + 1.0f;
    const float a11 = h11 * (1.0f + 1.0e-4f) + 1.0f;
    const float det = a00 * a11 - h01 * h01;
    if (!(det > 0.0f) || !finite(det)) {
      return res;
    }
    const float dar = clampf(-(a11 * g0 - h01 * g1) / det, -0.05f, 0.05f);
    const float dmu = clampf(-(-h01 * g0 + a00 * g1) / det, -0.2f, 0.2f);
    ar = clampf(ar + dar, -0.5f, 0.5f);
    mu = clampf(mu + dmu, kMuMin, kMuMax);
  }
  // Information on mu once alpha_r is eliminated (Schur complement).
  const float h00 = j00 * j00 + j10 * j10;
  const float h01 = j00 * j01 + j10 * j11;
  const float h11 = j01 * j01 + j11 * j11;
  const float info = h00 > 0.0f ? h11 - h01 * h01 / h00 : 0.0f;
  res.mu = mu;
  res.alpha_rear_rad = ar;
  res.sigma_mu = info > 0.0f ? minf(sigma_f / std::sqrt(info), 1.0e3f) : 1.0e3f;
  const bool fits = absf(r0) < 3.0f * sigma_f && absf(r1) < 3.0f * sigma_f;
  res.fits = fits && finite(mu) && finite(ar);
  res.valid = fits && finite(res.sigma_mu) && res.sigma_mu < p.observer.mu_lateral_max_sigma &&
              finite(mu) && finite(ar);
  return res;
}

void MuEstimator::init(const Params& p, float dt_s) {
  p_ = p;
  dt_ = dt_s;
  util_a_ = lowpass_coeff(p.observer.mu_bound_filter_hz, dt_s);
  rls_.init(p);
  reset();
}

void MuEstimator::reset() {
  rls_.reset(p_.tire.mu_default);
  state_ = p_.tire.mu_default;
  used_ = state_;
  util_ = 0.0f;
  bound_ = 0.0f;
  confidence_ = 0.0f;
  event_conf_ = 0.0f;
  last_event_us_ = 0;
  last_long_us_ = 0;
  have_event_ = false;
  have_long_ = false;
  identified_ = false;
  long_active_ = false;
  lat_active_ = false;
  reject_s_ = 0.0f;
}

void MuEstimator::step(std::uint64_t t, const MuSample samples[4], float ax, float ay,
                       bool accel_valid, const LateralMuResult& lat) {
  long_active_ = false;
  lat_active_ = false;
  bool event = false;

  // 1. Longitudinal identification.
  if (p_.observer.mu_identification) {
    bool any = false;
    for (int i = 0; i < 4; ++i) {
      if (!samples[i].valid || !rls_.excited(samples[i].slip, samples[i].rho)) {
        continue;
      }
      if (!any && (!have_long_ || t - last_long_us_ > kReseedUs)) {
        rls_.reset(state_);  // a new excitation phase starts from the value in use
      }
      any = rls_.update(samples[i].slip, samples[i].rho) || any;
    }
    if (any) {
      have_long_ = true;
      last_long_us_ = t;
      if (rls_.accepted() >= kRlsMinAccepted) {
        state_ = rls_.mu();
        long_active_ = true;
        event = true;
        event_conf_ = rls_.confidence();
      }
    }
  }
  const bool long_recent = have_long_ && t - last_long_us_ <= kLongBlocksLateralUs;

  // 2. Utilised-friction lower bound (decaying at mu_bound_decay).
  float util_now = 0.0f;
  if (accel_valid && finite(ax) && finite(ay)) {
    util_now = std::sqrt(ax * ax + ay * ay) / kGravity_mps2;
    util_now = minf(util_now, kMuMax);
    util_ += util_a_ * (util_now - util_);
  }
  const float b_now = p_.observer.mu_lateral ? util_ * p_.observer.mu_bound_margin : 0.0f;
  bound_ = maxf(b_now, bound_ - p_.observer.mu_bound_decay_per_s * dt_);
  bound_ = clampf(bound_, 0.0f, kMuMax);
  if (p_.observer.mu_lateral && b_now > state_) {
    state_ = b_now;
    event = true;
    event_conf_ = maxf(event_conf_, 0.5f);
  }

  // 3. Lateral: follow the axle-force solution while it is informative and
  //    the longitudinal identification is not excited.
  //    Raising mu is always allowed (a higher mu only makes the model more
  //    linear); lowering it only once the data have rejected the mu in use
  //    for kLatRejectS: in a corner well below the limit the axle forces also
  //    fit a saturated solution with mu near the utilised friction, and a
  //    short transient (steering, yaw acceleration) must not select it.
  const bool lat_usable = p_.observer.mu_lateral && lat.valid && accel_valid &&
                          absf(ay) >= kLatMinAy && finite(lat.mu) && finite(lat.sigma_mu);
  // A leaky count: a fitting period takes back kLatRejectLeak of a rejecting one.
  if (!lat_usable) {
    reject_s_ = 0.0f;
  } else if (!lat.current_fits) {
    reject_s_ = minf(reject_s_ + dt_, 1.0f);
  } else {
    reject_s_ = maxf(reject_s_ - kLatRejectLeak * dt_, 0.0f);
  }
  const bool lowering = lat_usable && lat.mu < state_ - kLatLowerBand;
  if (lat_usable && !long_recent && (!lowering || reject_s_ >= kLatRejectS)) {
    const float gate = p_.observer.mu_lateral_max_sigma;
    const float w = clampf(2.0f * (1.0f - lat.sigma_mu / gate), 0.0f, 1.0f);
    if (w > 0.0f) {
      const float k = clampf(p_.observer.mu_lateral_gain_per_s * w * dt_, 0.0f, 1.0f);
      state_ += k * (clampf(lat.mu, kMuMin, kMuMax) - state_);
      lat_active_ = true;
      if (w >= 0.5f) {
        event = true;
        event_conf_ = maxf(event_conf_, clampf(1.0f - lat.sigma_mu / gate, 0.0f, 1.0f));
      }
    }
  }

  // 4. Hold and fallback.
  if (event) {
    have_event_ = true;
    last_event_us_ = t;
  }
  const float hold_us = p_.observer.mu_hold_s * 1.0e6f;
  const float age_us = have_event_ ? static_cast<float>(t - last_event_us_) : 0.0f;
  identified_ = have_event_ && age_us <= hold_us;
  if (!identified_) {
    const float dm = p_.observer.mu_return_rate_per_s * dt_;
    state_ += clampf(p_.tire.mu_default - state_, -dm, dm);
    event_conf_ = 0.0f;
  }
  state_ = clampf(finite(state_) ? state_ : p_.tire.mu_default, kMuMin, kMuMax);
  used_ = clampf(maxf(state_, bound_), kMuMin, kMuMax);
  confidence_ = identified_ ? clampf(event_conf_ * (1.0f - age_us / maxf(hold_us, 1.0f)), 0.0f, 1.0f)
                            : 0.0f;
}

}  // namespace betamu::core
