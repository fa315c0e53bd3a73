// Tests of Estimator::step's stage sequence (firmware/core/src/estimator.cpp,
// signals.cpp; docs/observer.md, "One step"): the validation stage flags an
// input that is not configured, not flagged valid, not finite or beyond its
// bound of input_limits.hpp as not ok and keeps its raw value for the
// plausibility stage, which then zeroes it; a rejected input is missing (its
// status flag drops), not excluded (ExcludedInput stays 0), and never reaches
// an output; an implausible input is excluded (its ExcludedInput bit) and no
// later stage reads it; the offset stage runs before the loads stage; the
// speed stage takes GROUND_SPEED when configured and valid.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "betamu/core/estimator.hpp"
#include "betamu/core/input_limits.hpp"
#include "betamu/core/loads.hpp"
#include "betamu/core/mu_estimator.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu;
using namespace betamu::core;

namespace {

/// Straight driving at v_mps (or standing, v_mps = 0): consistent inputs,
/// every signal valid.
EstimatorInputs straight(const Params& p, float v_mps, std::uint64_t t_us) {
  EstimatorInputs in;
  in.time_us = t_us;
  in.yaw_rate_valid = in.lat_accel_valid = in.long_accel_valid = in.steering_valid = true;
  for (int i = 0; i < 4; ++i) {
    in.wheel_speed_radps[i] = v_mps / p.wheel.radius_m;
    in.wheel_speed_valid[i] = true;
    in.motor_current_valid[i] = true;
  }
  in.ground_speed_mps = v_mps;
  in.ground_speed_valid = true;
  return in;
}

bool all_finite(const EstimatorOutputs& o) {
  const float scalars[] = {o.beta_rad, o.yaw_rate_est_radps, o.alpha_front_rad, o.alpha_rear_rad,
                           o.mu, o.mu_model, o.mu_uncertainty, o.mu_confidence, o.speed_mps,
                           o.yaw_moment_nm, o.beta_kinematic_rad, o.cp_front_n_per_rad,
                           o.cp_rear_n_per_rad, o.gain_coupling, o.ay_residual_mps2,
                           o.mu_longitudinal, o.mu_lower_bound, o.yaw_rate_offset_radps,
                           o.lat_accel_offset_mps2, o.long_accel_offset_mps2, o.mu_lateral,
                           o.mu_lateral_sigma, o.cornering_scale};
  for (float x : scalars) {
    if (!std::isfinite(x)) return false;
  }
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(o.fx_n[i]) || !std::isfinite(o.fz_n[i])) return false;
  }
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      if (!std::isfinite(o.gain_k[r][c])) return false;
    }
  }
  return true;
}

constexpr std::uint64_t kPeriod_us = 10000;  // the default observer.period_ms, us

/// An estimator on parameters p, stepped period by period from t = 0.
struct Run {
  explicit Run(const Params& params) : p(params) { est.init(p); }
  /// n periods of straight() at v_mps.
  void straight_for(int n, float v_mps) {
    for (int k = 0; k < n; ++k) step(straight(p, v_mps, t));
  }
  void step(const EstimatorInputs& in) {
    est.step(in, out);
    t += kPeriod_us;
  }
  Params p;
  Estimator est;
  EstimatorOutputs out;
  std::uint64_t t = 0;  ///< the next period's time, us
};
}  // namespace

TEST_GROUP(estimator_stages) {};

// The period's cos and sin of the steering angle (SteeringTrig): the held
// values only for the very angle (its bits) they were computed for, else
// std::cos and std::sin of the angle asked for; an empty cache (a StageValues
// or LateralMuInput built by hand) is never read as a value, NaN included.
TEST(estimator_stages, steering_trig_is_the_angle_asked_for) {
  auto same = [](float a, float b) {
    std::uint32_t x = 0u, y = 0u;
    std::memcpy(&x, &a, sizeof x);
    std::memcpy(&y, &b, sizeof y);
    return x == y;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (const float d : {0.0f, -0.0f, 0.3f, -1.0f, 1.0e-30f, nan, std::nanf("")}) {
    StageValues empty;
    LateralMuInput lat;
    const SinCos a = empty.steer_trig.of(d), b = lat.steer_trig.of(d);
    CHECK(same(std::cos(d), a.c) && same(std::sin(d), a.s));
    CHECK(same(std::cos(d), b.c) && same(std::sin(d), b.s));
    StageValues set;
    set.steer_trig.set(0.3f);
    const SinCos c = set.steer_trig.of(d);
    CHECK(same(std::cos(d), c.c) && same(std::sin(d), c.s));
  }
  // -0 and +0 are different bits: the cache of +0 does not answer for -0.
  StageValues z;
  z.steer_trig.set(0.0f);
  CHECK(std::signbit(z.steer_trig.of(-0.0f).s));
}

// Each input at its bound is ok, just beyond it, or NaN / Inf, it is not;
// the value is kept as it came (the plausibility stage sees it).
TEST(estimator_stages, validation_rejects_non_finite_and_out_of_range_inputs) {
  Params p = default_params();
  p.inputs.ground_speed = true;
  EstimatorInputs in = straight(p, 20.0f, 0);
  in.yaw_rate_radps = kYawRateMax_radps;
  in.lat_accel_mps2 = -kAccelMax_mps2;
  in.road_wheel_angle_rad = kRoadWheelMax_rad;
  in.motor_current_a[0] = kCurrentMax_a;
  in.ground_speed_mps = kGroundSpeedMax_mps;
  Signals s = validate_inputs(in, p);
  CHECK(s.yaw_rate_ok && s.lat_accel_ok && s.long_accel_ok && s.steering_ok && s.ground_speed_ok);
  for (int i = 0; i < 4; ++i) CHECK(s.wheel_speed_ok[i] && s.motor_current_ok[i]);
  CHECK_EQUAL(0u, s.excluded_inputs);

  in.yaw_rate_radps = std::nanf("");
  in.lat_accel_mps2 = -INFINITY;
  in.long_accel_mps2 = 1.001f * kAccelMax_mps2;
  in.road_wheel_angle_rad = -1.001f * kRoadWheelMax_rad;
  in.wheel_speed_radps[1] = 1.001f * kWheelSpeedMax_radps;
  in.motor_current_a[2] = -1.001f * kCurrentMax_a;
  in.ground_speed_mps = INFINITY;
  s = validate_inputs(in, p);
  CHECK_FALSE(s.yaw_rate_ok);
  CHECK_FALSE(s.lat_accel_ok);
  CHECK_FALSE(s.long_accel_ok);
  CHECK_FALSE(s.steering_ok);
  CHECK_FALSE(s.wheel_speed_ok[1]);
  CHECK_FALSE(s.motor_current_ok[2]);
  CHECK_FALSE(s.ground_speed_ok);
  CHECK(s.wheel_speed_ok[0] && s.wheel_speed_ok[2] && s.wheel_speed_ok[3]);
  CHECK(s.motor_current_ok[0] && s.motor_current_ok[1] && s.motor_current_ok[3]);
  CHECK(std::isnan(s.yaw_rate_radps));  // raw, for the plausibility stage
  DOUBLES_EQUAL(1.001f * kAccelMax_mps2, s.long_accel_mps2, 0.0);

  // ... and zero_rejected (the end of the plausibility stage) zeroes them.
  zero_rejected(s);
  DOUBLES_EQUAL(0.0, s.yaw_rate_radps, 0.0);
  DOUBLES_EQUAL(0.0, s.lat_accel_mps2, 0.0);
  DOUBLES_EQUAL(0.0, s.long_accel_mps2, 0.0);
  DOUBLES_EQUAL(0.0, s.delta_rad, 0.0);
  DOUBLES_EQUAL(0.0, s.wheel_speed_radps[1], 0.0);
  DOUBLES_EQUAL(0.0, s.motor_current_a[2], 0.0);
  DOUBLES_EQUAL(0.0, s.ground_speed_mps, 0.0);
  DOUBLES_EQUAL(20.0f / p.wheel.radius_m, s.wheel_speed_radps[0], 0.0);  // ok values untouched
}

// A valid value is not ok without its valid flag, nor when the vehicle does
// not have the input (inputs.*; GROUND_SPEED is off by default).
TEST(estimator_stages, validation_needs_the_valid_flag_and_the_configured_input) {
  Params p = default_params();
  EstimatorInputs in = straight(p, 20.0f, 0);
  Signals s = validate_inputs(in, p);
  CHECK_FALSE(s.ground_speed_ok);  // inputs.ground_speed = false by default
  CHECK(s.wheel_speed_ok[3] && s.motor_current_ok[3]);
  in.yaw_rate_valid = false;
  in.wheel_speed_valid[3] = false;
  s = validate_inputs(in, p);
  CHECK_FALSE(s.yaw_rate_ok);
  CHECK_FALSE(s.wheel_speed_ok[3]);
  CHECK(s.wheel_speed_ok[2]);
  p.inputs.wheel_speeds = false;
  p.inputs.motor_currents = false;
  s = validate_inputs(straight(p, 20.0f, 0), p);
  for (int i = 0; i < 4; ++i) CHECK(!s.wheel_speed_ok[i] && !s.motor_current_ok[i]);
}

// Through the whole step: a NaN yaw rate is missing for that period
// (BetaValid = 0), not excluded (ExcludedInput 0) and no clamp (the numeric
// guard stays off); every output stays finite and the observer's yaw rate
// reads 0, not the NaN; the next valid period BetaValid returns.
TEST(estimator_stages, a_non_finite_input_is_missing_not_excluded) {
  Run r(default_params());
  const EstimatorOutputs& out = r.out;
  r.straight_for(300, 20.0f);
  CHECK(out.status.flags.beta_valid);
  CHECK(out.status.flags.speed_valid);
  CHECK_EQUAL(0u, out.excluded_inputs);

  EstimatorInputs bad = straight(r.p, 20.0f, r.t);
  bad.yaw_rate_radps = std::nanf("");
  r.step(bad);
  CHECK_FALSE(out.status.flags.beta_valid);
  CHECK_EQUAL(0u, out.excluded_inputs);
  CHECK_FALSE(out.status.flags.numeric_guard);
  CHECK(all_finite(out));
  DOUBLES_EQUAL(0.0, out.yaw_rate_est_radps, 0.0);
  CHECK(out.status.flags.speed_valid);  // the speed stage does not need the yaw rate

  r.straight_for(1, 20.0f);
  CHECK(out.status.flags.beta_valid);
}

// At standstill the offset stage learns the accelerometers' offsets, and the
// loads stage gets the accelerations with them removed: the published loads
// are exactly wheel_loads(a_x - b_x, a_y - b_y), which differ from the loads
// of the raw readings by the transfer of a 0.3 m/s^2 offset (about 70 N).
TEST(estimator_stages, offsets_are_removed_before_the_loads) {
  Run r(default_params());
  const Params& p = r.p;
  const EstimatorOutputs& out = r.out;
  for (int k = 0; k < 300; ++k) {
    EstimatorInputs in = straight(p, 0.0f, r.t);
    in.lat_accel_mps2 = 0.3f;
    in.long_accel_mps2 = 0.2f;
    r.step(in);
  }
  DOUBLES_EQUAL(0.3, out.lat_accel_offset_mps2, 0.01);
  DOUBLES_EQUAL(0.2, out.long_accel_offset_mps2, 0.01);
  float fz[4], fz_raw[4];
  wheel_loads(p, 0.2f - out.long_accel_offset_mps2, 0.3f - out.lat_accel_offset_mps2, fz);
  wheel_loads(p, 0.2f, 0.3f, fz_raw);
  for (int i = 0; i < 4; ++i) DOUBLES_EQUAL(fz[i], out.fz_n[i], 0.0);
  CHECK(std::fabs(fz_raw[1] - out.fz_n[1]) > 50.0f);
  CHECK_FALSE(out.status.flags.beta_valid);  // below observer.min_speed
}

// The speed stage: GROUND_SPEED when configured and valid, exactly; when it
// turns invalid (Inf) the wheels are the speed.
TEST(estimator_stages, the_speed_stage_prefers_ground_speed) {
  Params p = default_params();
  p.inputs.ground_speed = true;
  Run r(p);
  const EstimatorOutputs& out = r.out;
  r.straight_for(100, 15.0f);
  CHECK(out.status.flags.speed_from_ground);
  DOUBLES_EQUAL(15.0, out.speed_mps, 0.0);
  EstimatorInputs in = straight(p, 15.0f, r.t);
  in.ground_speed_mps = INFINITY;
  r.step(in);
  CHECK_FALSE(out.status.flags.speed_from_ground);
  CHECK(out.status.flags.speed_valid);
  DOUBLES_EQUAL(15.0, out.speed_mps, 0.05);
  CHECK_EQUAL(0u, out.excluded_inputs);
}

// The plausibility stage: a LongAccel of 32.767 m/s^2 is within its
// representation bound (50 m/s^2, so validation passes it) but beyond any
// tire's grip: it is excluded (ExcludedInput bit kExLongAccel) and zeroed,
// so the loads stage computes the level loads, not a 3.3 g pitch transfer.
TEST(estimator_stages, an_implausible_input_is_excluded_and_no_stage_reads_it) {
  Run r(default_params());
  const Params& p = r.p;
  const EstimatorOutputs& out = r.out;
  r.straight_for(200, 20.0f);
  CHECK_EQUAL(0u, out.excluded_inputs);
  EstimatorInputs in = straight(p, 20.0f, r.t);
  in.long_accel_mps2 = 32.767f;
  CHECK(validate_inputs(in, p).long_accel_ok);
  r.step(in);
  CHECK_EQUAL(static_cast<unsigned>(kExLongAccel), static_cast<unsigned>(out.excluded_inputs));
  DOUBLES_EQUAL(0.0, out.long_accel_offset_mps2, 0.0);  // never at standstill: no a_x offset
  float level[4], pitched[4];
  wheel_loads(p, 0.0f, 0.0f - out.lat_accel_offset_mps2, level);
  wheel_loads(p, 32.767f, 0.0f, pitched);
  for (int i = 0; i < 4; ++i) DOUBLES_EQUAL(level[i], out.fz_n[i], 0.0);
  CHECK(std::fabs(pitched[0] - out.fz_n[0]) > 1000.0f);
  CHECK(out.status.flags.beta_valid);  // beta does not need LongAccel
}

// The one output guard (guard_outputs, the last act of Estimator::step).
TEST(estimator_stages, the_output_guard_keeps_friction_detail_finite_and_in_range) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EstimatorOutputs o;
  o.mu = 1.0f;
  o.mu_model = 1.2f;
  o.mu_lower_bound = 0.7f;
  o.mu_uncertainty = 0.04f;
  o.cornering_scale = 0.9f;
  o.status.flags.lower_bound_valid = true;
  o.status.flags.beta_valid = true;
  CHECK_FALSE(guard_outputs(o, 0.9f));
  DOUBLES_EQUAL(1.2f, o.mu_model, 0.0);
  DOUBLES_EQUAL(0.7f, o.mu_lower_bound, 0.0);
  DOUBLES_EQUAL(0.04f, o.mu_uncertainty, 0.0);
  DOUBLES_EQUAL(0.9f, o.cornering_scale, 0.0);
  CHECK_TRUE(o.status.flags.lower_bound_valid);

  EstimatorOutputs bad = o;
  bad.mu_lower_bound = nan;
  CHECK_TRUE(guard_outputs(bad, 0.9f));
  DOUBLES_EQUAL(0.0, bad.mu_lower_bound, 0.0);
  CHECK_FALSE(bad.status.flags.lower_bound_valid);
  CHECK_TRUE(bad.status.flags.beta_valid);  // a bad friction detail says nothing about beta
  bad = o;
  bad.mu_lower_bound = -0.1f;
  CHECK_TRUE(guard_outputs(bad, 0.9f));
  DOUBLES_EQUAL(0.0, bad.mu_lower_bound, 0.0);
  CHECK_FALSE(bad.status.flags.lower_bound_valid);
  bad = o;
  bad.mu_uncertainty = inf;
  CHECK_TRUE(guard_outputs(bad, 0.9f));
  DOUBLES_EQUAL(2.0, bad.mu_uncertainty, 0.0);
  bad = o;
  bad.mu_uncertainty = -1.0f;
  CHECK_TRUE(guard_outputs(bad, 0.9f));
  DOUBLES_EQUAL(2.0, bad.mu_uncertainty, 0.0);
  bad = o;
  bad.cornering_scale = -inf;
  CHECK_TRUE(guard_outputs(bad, 0.9f));
  DOUBLES_EQUAL(1.0, bad.cornering_scale, 0.0);
  bad = o;
  bad.cornering_scale = 0.0f;
  CHECK_TRUE(guard_outputs(bad, 0.9f));
  DOUBLES_EQUAL(1.0, bad.cornering_scale, 0.0);
  bad = o;
  bad.mu_model = nan;
  CHECK_TRUE(guard_outputs(bad, 0.9f));
  DOUBLES_EQUAL(0.9f, bad.mu_model, 0.0);
  CHECK_FALSE(bad.status.flags.beta_valid);  // the observer's own parameter: beta is suspect
}
