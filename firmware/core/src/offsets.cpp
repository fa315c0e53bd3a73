#include "betamu/core/offsets.hpp"

#include "betamu/core/math.hpp"

namespace betamu::core {
namespace {
constexpr float kYawOffsetMax_radps = 0.1f;
constexpr float kAccelOffsetMax_mps2 = 1.0f;
constexpr float kStillWheel_radps = 0.05f;
constexpr float kStillTime_s = 0.5f;
constexpr float kStraightTime_s = 1.0f;
constexpr float kStraightDelta_rad = 0.01f;
constexpr float kStraightYaw_radps = 0.03f;  // beyond the offset bound: corrected value
constexpr float kStraightAy_mps2 = 0.5f;
constexpr float kStraightSpeed_mps = 5.0f;
constexpr int kStandMeanMax = 1000000;  // bound of the sample count
}  // namespace

void OffsetEstimator::init(const Params& p, float dt_s) {
  wheelbase_m_ = p.vehicle.cg_to_front_axle_m + p.vehicle.cg_to_rear_axle_m;
  enabled_ = p.observer.offset_estimation;
  dt_ = dt_s;
  k_stand_ = tau_coeff(p.observer.offset_standstill_tau_s, dt_s);
  k_drive_ = tau_coeff(p.observer.offset_driving_tau_s, dt_s);
  reset();
}

void OffsetEstimator::reset() {
  b_gamma_ = b_ay_ = b_ax_ = 0.0f;
  still_s_ = straight_s_ = 0.0f;
  standstill_ = false;
  n_stand_ = 0;
}

void OffsetEstimator::step(const Signals& in, float speed_mps, bool speed_valid) {
  const bool g_ok = in.yaw_rate_ok;  // validated: input_limits.hpp, plausibility.hpp
  const bool ay_ok = in.lat_accel_ok;
  const bool ax_ok = in.long_accel_ok;

  // Standstill: every valid wheel at rest (at least two), GROUND_SPEED too.
  int n = 0;
  bool moving = false;
  for (int i = 0; i < 4; ++i) {
    if (in.wheel_speed_ok[i]) {
      ++n;
      moving = moving || absf(in.wheel_speed_radps[i]) > kStillWheel_radps;
    }
  }
  bool ground_still = false;
  if (in.ground_speed_ok) {
    moving = moving || absf(in.ground_speed_mps) > 0.02f;
    ground_still = !moving;
  }
  const bool quiet = (!g_ok || absf(in.yaw_rate_radps - b_gamma_) < 0.05f) &&
                     (!ay_ok || absf(in.lat_accel_mps2 - b_ay_) < 0.5f) &&
                     (!ax_ok || absf(in.long_accel_mps2 - b_ax_) < 0.5f);
  const bool still_now = !moving && (n >= 2 || ground_still) && quiet;
  still_s_ = still_now ? minf(still_s_ + dt_, 100.0f) : 0.0f;
  standstill_ = still_s_ >= kStillTime_s;
  if (standstill_) {
    // Running mean of the standstill samples until they span one time
    // constant, then the first-order filter: the first standstill gives the
    // mean of its samples instead of 1 - exp(-t/tau) of the offset.
    if (n_stand_ < kStandMeanMax) ++n_stand_;
    const float k = maxf(k_stand_, 1.0f / static_cast<float>(n_stand_));
    if (g_ok) b_gamma_ += k * (in.yaw_rate_radps - b_gamma_);
    if (ay_ok) b_ay_ += k * (in.lat_accel_mps2 - b_ay_);
    if (ax_ok) b_ax_ += k * (in.long_accel_mps2 - b_ax_);
  } else {
    const float v = speed_mps;
    const bool straight_now =
        speed_valid && finite(v) && v > kStraightSpeed_mps && in.steering_ok &&
        usable(in.delta_rad, kStraightDelta_rad) && g_ok && ay_ok &&
        absf(in.yaw_rate_radps - b_gamma_) < kStraightYaw_radps &&
        absf(in.lat_accel_mps2 - b_ay_) < kStraightAy_mps2;
    straight_s_ = straight_now ? minf(straight_s_ + dt_, 100.0f) : 0.0f;
    if (straight_s_ >= kStraightTime_s) {
      const float wb = wheelbase_m_;
      const float gamma_kin = v * in.delta_rad / wb;
      b_gamma_ += k_drive_ * ((in.yaw_rate_radps - gamma_kin) - b_gamma_);
      b_ay_ += k_drive_ * ((in.lat_accel_mps2 - v * gamma_kin) - b_ay_);
    }
  }
  b_gamma_ = clampf(b_gamma_, -kYawOffsetMax_radps, kYawOffsetMax_radps);
  b_ay_ = clampf(b_ay_, -kAccelOffsetMax_mps2, kAccelOffsetMax_mps2);
  b_ax_ = clampf(b_ax_, -kAccelOffsetMax_mps2, kAccelOffsetMax_mps2);
}

}  // namespace betamu::core
