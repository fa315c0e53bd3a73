// Fuzz target: the estimation core (firmware/core, Estimator::step) on raw
// float bit patterns (NaN, Inf, subnormals, huge values) and random Valid
// flags, then a fixed clean input sequence. Input layout:
//   byte 0: bit 0 observer.model linear, bit 1 vehicle with GROUND_SPEED,
//           bit 2 no motor currents, bit 3 gain structure paper
//   then per period (kStepBytes): 13 floats (yaw rate, a_y, a_x, road-wheel
//   angle, 4 wheel speeds, 4 motor currents, GROUND_SPEED) and 2 bytes of
//   Valid flags; at most kMaxPrefix periods.
// Invariants, every period:
// - no crash, no undefined behaviour (ASan/UBSan);
// - every float output finite and within its bound: beta, beta_kinematic
//   |.| <= 0.7 rad, yaw-rate estimate |.| <= 3 rad/s, slip angles |.| <= 1.6
//   rad, mu in [0.05, 2], mu_model in [0.05, 2], confidence in [0, 1], speed
//   |.| <= 150 m/s, F_x |.| <= 30 kN, the rest finite;
// - BetaValid only with usable yaw rate, a_y and steering inputs (Valid flag
//   set, finite) and a valid speed of at least observer.min_speed;
// - MuIdentified and the mu flags are consistent (mu_held only when identified).
// Recovery: after the fuzzed prefix, straight driving at 20 m/s with every
// input valid and consistent. BetaValid must be back within the bound of
// recovery_bound_periods (what holds on the code today: T_lock of the speed
// estimator plus the plausibility checks' return, seconds; docs/fuzzing.md).
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "betamu/core/estimator.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"
#include "fuzz_support.hpp"
#include "recovery_bound.hpp"

namespace core = betamu::core;

namespace {

constexpr std::size_t kStepBytes = 13 * 4 + 2;  ///< bytes of one fuzzed period
static_assert(kStepBytes == 54, "13 floats and 2 bytes of Valid flags");
constexpr std::size_t kMaxPrefix = 400;  ///< fuzzed periods at most (4 s at 10 ms)
/// Clean periods after the prefix at most (20 s at 10 ms).
constexpr int kCleanPeriods = 2000;
void check_outputs(const core::EstimatorInputs& in, const core::EstimatorOutputs& o,
                   const betamu::Params& p) {
  const auto in_range = [](float x, float lo, float hi) { return std::isfinite(x) && x >= lo && x <= hi; };
  FUZZ_CHECK(in_range(o.beta_rad, -0.7f, 0.7f), "beta %g", static_cast<double>(o.beta_rad));
  FUZZ_CHECK(in_range(o.beta_kinematic_rad, -0.7f, 0.7f), "beta_kin %g", static_cast<double>(o.beta_kinematic_rad));
  FUZZ_CHECK(in_range(o.yaw_rate_est_radps, -3.0f, 3.0f), "yaw est %g", static_cast<double>(o.yaw_rate_est_radps));
  FUZZ_CHECK(in_range(o.alpha_front_rad, -1.6f, 1.6f), "alpha_f %g", static_cast<double>(o.alpha_front_rad));
  FUZZ_CHECK(in_range(o.alpha_rear_rad, -1.6f, 1.6f), "alpha_r %g", static_cast<double>(o.alpha_rear_rad));
  FUZZ_CHECK(in_range(o.mu, core::kMuMin, core::kMuMax), "mu %g", static_cast<double>(o.mu));
  FUZZ_CHECK(in_range(o.mu_model, core::kMuMin, core::kMuMax), "mu_model %g", static_cast<double>(o.mu_model));
  FUZZ_CHECK(in_range(o.mu_uncertainty, 0.0f, 1.0e3f), "mu_uncertainty %g", static_cast<double>(o.mu_uncertainty));
  FUZZ_CHECK(in_range(o.mu_confidence, 0.0f, 1.0f), "mu_confidence %g", static_cast<double>(o.mu_confidence));
  FUZZ_CHECK(in_range(o.speed_mps, -150.0f, 150.0f), "speed %g", static_cast<double>(o.speed_mps));
  FUZZ_CHECK(in_range(o.yaw_moment_nm, -1.0e5f, 1.0e5f), "yaw moment %g", static_cast<double>(o.yaw_moment_nm));
  for (int i = 0; i < 4; ++i) {
    FUZZ_CHECK(in_range(o.fx_n[i], -core::kDriveForceMax_n, core::kDriveForceMax_n), "fx[%d] %g", i,
               static_cast<double>(o.fx_n[i]));
    FUZZ_CHECK(in_range(o.fz_n[i], -1.0e6f, 1.0e6f), "fz[%d] %g", i, static_cast<double>(o.fz_n[i]));
  }
  const float others[] = {o.cp_front_n_per_rad, o.cp_rear_n_per_rad, o.gain_k[0][0], o.gain_k[0][1],
                          o.gain_k[1][0], o.gain_k[1][1], o.gain_coupling, o.ay_residual_mps2,
                          o.mu_longitudinal, o.mu_lower_bound, o.yaw_rate_offset_radps,
                          o.lat_accel_offset_mps2, o.long_accel_offset_mps2, o.mu_lateral,
                          o.mu_lateral_sigma, o.cornering_scale};
  for (float x : others) FUZZ_CHECK(std::isfinite(x), "a diagnostic output is %g", static_cast<double>(x));
  if (o.status.flags.beta_valid) {
    FUZZ_CHECK(in.yaw_rate_valid && std::isfinite(in.yaw_rate_radps), "BetaValid without yaw rate");
    FUZZ_CHECK(in.lat_accel_valid && std::isfinite(in.lat_accel_mps2), "BetaValid without a_y");
    FUZZ_CHECK(in.steering_valid && std::isfinite(in.road_wheel_angle_rad), "BetaValid without steering");
    FUZZ_CHECK(o.status.flags.speed_valid && o.speed_mps >= p.observer.min_speed_mps,
               "BetaValid at speed %g", static_cast<double>(o.speed_mps));
  }
  FUZZ_CHECK(!o.status.flags.mu_held || o.status.flags.mu_identified,
             "mu_held without MuIdentified");
}

core::EstimatorInputs clean_input(std::uint64_t t_us, const betamu::Params& p) {
  const float kSpeed_mps = fuzz::kCleanSpeed_mps;
  core::EstimatorInputs in;
  in.time_us = t_us;
  in.yaw_rate_valid = in.lat_accel_valid = in.long_accel_valid = in.steering_valid = true;
  for (int i = 0; i < 4; ++i) {
    in.wheel_speed_radps[i] = kSpeed_mps / p.wheel.radius_m;
    in.wheel_speed_valid[i] = true;
    in.motor_current_a[i] = 0.0f;
    in.motor_current_valid[i] = true;
  }
  in.ground_speed_mps = kSpeed_mps;
  in.ground_speed_valid = true;
  return in;
}

bool g_report = false;  ///< FUZZ_ESTIMATOR_REPORT set: print the recovery time, assert nothing
constexpr int kReportPeriods = 60000;  ///< the horizon then (600 s)

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_report = std::getenv("FUZZ_ESTIMATOR_REPORT") != nullptr;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes b(data, size);
  betamu::Params p = betamu::default_params();
  const std::uint8_t mode = b.u8();
  if (mode & 1u) p.observer.model = betamu::ObserverModel::Linear;
  if (mode & 2u) p.inputs.ground_speed = true;
  if (mode & 4u) p.inputs.motor_currents = false;
  if (mode & 8u) p.observer.gain = betamu::GainStructure::Paper;
  static core::Estimator est;  // large: not on the stack
  est.init(p);
  const std::uint64_t period_us = 1000ull * p.observer.period_ms;
  std::uint64_t t_us = 0;
  core::EstimatorOutputs out;
  std::size_t steps = 0;
  while (b.left() > 0 && steps < kMaxPrefix) {
    core::EstimatorInputs in;
    in.time_us = t_us;
    in.yaw_rate_radps = b.f32();
    in.lat_accel_mps2 = b.f32();
    in.long_accel_mps2 = b.f32();
    in.road_wheel_angle_rad = b.f32();
    for (float& w : in.wheel_speed_radps) w = b.f32();
    for (float& c : in.motor_current_a) c = b.f32();
    in.ground_speed_mps = b.f32();
    const std::uint16_t v = b.u16();
    in.yaw_rate_valid = (v & 1u) != 0u;
    in.lat_accel_valid = (v & 2u) != 0u;
    in.long_accel_valid = (v & 4u) != 0u;
    in.steering_valid = (v & 8u) != 0u;
    for (int i = 0; i < 4; ++i) {
      in.wheel_speed_valid[i] = (v & (16u << i)) != 0u;
      in.motor_current_valid[i] = (v & (256u << i)) != 0u;
    }
    in.ground_speed_valid = (v & 4096u) != 0u;
    est.step(in, out);
    check_outputs(in, out, p);
    t_us += period_us;
    ++steps;
  }
  // The speed the clean sequence starts from (none: it starts at the wheels').
  const float v0 = out.status.flags.speed_valid ? out.speed_mps : fuzz::kCleanSpeed_mps;
  const int bound = fuzz::recovery_bound_periods(v0, p);
  int regained = -1;     // clean periods until BetaValid = 1
  int speed_right = -1;  // ... until BetaValid = 1 with the speed within 10 % + 0.5 m/s of 20 m/s
  const int horizon = g_report ? kReportPeriods : (bound < kCleanPeriods ? bound : kCleanPeriods);
  for (int k = 0; k < horizon; ++k) {
    const core::EstimatorInputs in = clean_input(t_us, p);
    est.step(in, out);
    check_outputs(in, out, p);
    t_us += period_us;
    if (out.status.flags.beta_valid && regained < 0) regained = k + 1;
    if (out.status.flags.beta_valid && std::fabs(out.speed_mps - fuzz::kCleanSpeed_mps) <= 2.5f) {
      speed_right = k + 1;
      break;
    }
    if (!g_report && regained > 0) break;
  }
  if (g_report) {
    std::printf("estimator-recovery mode %u prefix %zu v0 %.2f bound %d regained %d speed-right %d\n",
                mode & 15u, steps, static_cast<double>(v0), bound, regained, speed_right);
    return 0;
  }
  if (bound <= kCleanPeriods) {
    FUZZ_CHECK(regained >= 1, "BetaValid not back within %d clean periods (v0 %g m/s, prefix of %zu periods)",
               bound, static_cast<double>(v0), steps);
  } else if (regained < 0) {
    const float dt_s = 0.001f * static_cast<float>(p.observer.period_ms);
    const float left = (fuzz::kCleanSpeed_mps - v0) *
                       std::exp(-static_cast<float>(kCleanPeriods) * dt_s / p.observer.speed_slip_tau_s);
    const float tol = 0.3f + 0.03f * fuzz::kCleanSpeed_mps;  // the speed estimator's tolerance
    FUZZ_CHECK(out.status.flags.speed_valid &&
                   std::fabs(fuzz::kCleanSpeed_mps - out.speed_mps) <= std::fabs(left) + tol + 0.1f,
               "speed %g m/s after %d clean periods from v0 %g m/s: slower than speed_slip_tau",
               static_cast<double>(out.speed_mps), kCleanPeriods, static_cast<double>(v0));
  }
  return 0;
}
