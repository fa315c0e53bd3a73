// Robustness sweep of the estimation core: whatever the inputs,
// every output is finite, the states and gains stay bounded, and mu stays in
// its range. Inputs are drawn from a fixed-seed generator over the whole
// physical envelope and beyond (v from -20 to 80 m/s, any slip angle through
// the observer's state, mu_default from 0.05 to 2) and mixed with zero,
// extreme, denormal, infinite and NaN values, with and without their valid
// flags. Each sweep runs the nonlinear observer (decoupled and paper gains)
// and the linear one.
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "betamu/core/estimator.hpp"
#include "betamu/core/observer.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu;
using namespace betamu::core;

namespace {

/// Deterministic generator (64-bit LCG, Knuth's constants): the same sweep on
/// every run and every machine.
class Lcg {
 public:
  explicit Lcg(std::uint64_t seed) : s_(seed) {}
  std::uint32_t next() {
    s_ = s_ * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::uint32_t>(s_ >> 33);
  }
  /// Uniform in [lo, hi].
  float uniform(float lo, float hi) {
    const float u = static_cast<float>(next() & 0xFFFFFFu) / static_cast<float>(0xFFFFFFu);
    return lo + (hi - lo) * u;
  }
  bool chance(unsigned percent) { return next() % 100u < percent; }

 private:
  std::uint64_t s_;
};

/// A hostile value: 0, +-FLT_MAX, a denormal, +-Inf or NaN.
float hostile(Lcg& g) {
  switch (g.next() % 8u) {
    case 0: return 0.0f;
    case 1: return FLT_MAX;
    case 2: return -FLT_MAX;
    case 3: return FLT_TRUE_MIN;
    case 4: return INFINITY;
    case 5: return -INFINITY;
    case 6: return NAN;
    default: return -NAN;
  }
}

/// Mostly a plausible value in [lo, hi]; sometimes a hostile one.
float value(Lcg& g, float lo, float hi, unsigned hostile_percent) {
  return g.chance(hostile_percent) ? hostile(g) : g.uniform(lo, hi);
}

constexpr float kWheelRadius_m = 0.3f;  // only to turn a speed into a plausible wheel speed

EstimatorInputs draw_inputs(Lcg& g, std::uint64_t time_us, float v_mps, unsigned hostile_percent) {
  EstimatorInputs in;
  in.time_us = time_us;
  in.yaw_rate_radps = value(g, -3.0f, 3.0f, hostile_percent);
  in.lat_accel_mps2 = value(g, -20.0f, 20.0f, hostile_percent);
  in.long_accel_mps2 = value(g, -15.0f, 15.0f, hostile_percent);
  in.road_wheel_angle_rad = value(g, -0.6f, 0.6f, hostile_percent);
  in.yaw_rate_valid = !g.chance(5);
  in.lat_accel_valid = !g.chance(5);
  in.long_accel_valid = !g.chance(5);
  in.steering_valid = !g.chance(5);
  for (int w = 0; w < 4; ++w) {
    const float slip = g.uniform(-0.5f, 0.5f);  // spinning and locking wheels too
    in.wheel_speed_radps[w] =
        g.chance(hostile_percent) ? hostile(g) : v_mps * (1.0f + slip) / kWheelRadius_m;
    in.wheel_speed_valid[w] = !g.chance(5);
    in.motor_current_a[w] = value(g, -1000.0f, 1000.0f, hostile_percent);
    in.motor_current_valid[w] = !g.chance(5);
  }
  in.ground_speed_mps = g.chance(hostile_percent) ? hostile(g) : v_mps;
  in.ground_speed_valid = g.chance(50);
  return in;
}

struct Bounds {
  float max_abs_k = 0.0f;
  float max_abs_beta_rad = 0.0f;
  float min_mu = 10.0f;
  float max_mu = 0.0f;
  int steps = 0;
  int nonfinite = 0;
};

bool finite(float x) { return std::isfinite(x); }

void check_outputs(const EstimatorOutputs& o, Bounds& b) {
  const float scalars[] = {o.beta_rad,           o.yaw_rate_est_radps,  o.alpha_front_rad,
                           o.alpha_rear_rad,     o.mu,                  o.mu_confidence,
                           o.speed_mps,          o.yaw_moment_nm,       o.beta_kinematic_rad,
                           o.cp_front_n_per_rad, o.cp_rear_n_per_rad,   o.gain_coupling,
                           o.ay_residual_mps2,   o.mu_longitudinal,     o.mu_lower_bound,
                           o.yaw_rate_offset_radps, o.lat_accel_offset_mps2,
                           o.long_accel_offset_mps2, o.mu_lateral,      o.mu_lateral_sigma};
  for (float x : scalars) b.nonfinite += finite(x) ? 0 : 1;
  for (int w = 0; w < 4; ++w) {
    b.nonfinite += finite(o.fx_n[w]) ? 0 : 1;
    b.nonfinite += finite(o.fz_n[w]) ? 0 : 1;
  }
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      b.nonfinite += finite(o.gain_k[r][c]) ? 0 : 1;
      if (finite(o.gain_k[r][c])) b.max_abs_k = std::fmax(b.max_abs_k, std::fabs(o.gain_k[r][c]));
    }
  }
  if (finite(o.beta_rad)) b.max_abs_beta_rad = std::fmax(b.max_abs_beta_rad, std::fabs(o.beta_rad));
  if (finite(o.mu)) {
    b.min_mu = std::fmin(b.min_mu, o.mu);
    b.max_mu = std::fmax(b.max_mu, o.mu);
  }
  ++b.steps;
}

/// Runs one configuration through a sweep: speed ramps over the envelope in
/// segments, the observer state is thrown to random slip angles now and then.
Bounds sweep(const Params& p, std::uint64_t seed, unsigned hostile_percent) {
  static Estimator est;  // large object: not on the test's stack
  est.init(p);
  Lcg g(seed);
  Bounds b;
  EstimatorOutputs out;
  std::uint64_t t_us = 0;
  const std::uint64_t period_us = betamu::period_us(p);
  for (int segment = 0; segment < 40; ++segment) {
    const float v_mps = g.uniform(-20.0f, 80.0f);
    if (g.chance(30)) est.set_observer_state(g.uniform(-1.5f, 1.5f), g.uniform(-3.0f, 3.0f));
    if (g.chance(10)) est.set_observer_state(hostile(g), hostile(g));
    for (int k = 0; k < 50; ++k) {
      t_us += period_us;
      est.step(draw_inputs(g, t_us, v_mps, hostile_percent), out);
      check_outputs(out, b);
    }
  }
  return b;
}

}  // namespace

TEST_GROUP(core_robustness){};

TEST(core_robustness, every_output_finite_and_bounded_over_the_envelope) {
  Params variants[3] = {default_params(), default_params(), default_params()};
  variants[1].observer.gain = GainStructure::Paper;
  variants[2].observer.model = ObserverModel::Linear;
  const float mu_defaults[] = {0.05f, 0.3f, 0.9f, 2.0f};
  const unsigned hostile_shares[] = {0u, 2u, 30u};
  int runs = 0;
  Bounds worst;
  for (const Params& base : variants) {
    for (float mu0 : mu_defaults) {
      for (unsigned h : hostile_shares) {
        Params p = base;
        p.tire.mu_default = mu0;
        const Bounds b = sweep(p, 0x5eed0000ull + static_cast<std::uint64_t>(runs), h);
        ++runs;
        CHECK_EQUAL(0, b.nonfinite);
        CHECK_EQUAL(2000, b.steps);
        // States bounded: beta within the observer's state bound.
        CHECK(b.max_abs_beta_rad <= kObserverBetaMax_rad);
        // mu within the identifier's range 0.05..2.0.
        CHECK(b.min_mu >= 0.05f);
        CHECK(b.max_mu <= 2.0f);
        worst.max_abs_k = std::fmax(worst.max_abs_k, b.max_abs_k);
        worst.max_abs_beta_rad = std::fmax(worst.max_abs_beta_rad, b.max_abs_beta_rad);
        worst.min_mu = std::fmin(worst.min_mu, b.min_mu);
        worst.max_mu = std::fmax(worst.max_mu, b.max_mu);
      }
    }
  }
  // Gains bounded: the largest |K| entry the sweep met, finite and below a
  // bound far above any designed gain (poles of a few 1/s at speeds >= the
  // minimum speed give entries of order 1..100).
  CHECK(worst.max_abs_k < 1.0e4f);
  std::printf("\n  robustness sweep: %d runs x 2000 steps, max |K| %.3g, max |beta| %.3f rad, mu %.3f..%.3f\n",
              runs, static_cast<double>(worst.max_abs_k), static_cast<double>(worst.max_abs_beta_rad),
              static_cast<double>(worst.min_mu), static_cast<double>(worst.max_mu));
}

// FaultCode 6 on beta's path: while the observer's beta state (or the
// published beta) has to be clamped to stay in range, the estimate cannot be
// trusted and BetaValid is 0; after the guard clears, BetaValid returns
// within 200 ms with beta back near the truth (straight driving: 0).
// Hostile but in-range inputs push the state to its bound: at 20 m/s, a
// road-wheel angle of -0.99 rad with no yaw rate and a lateral acceleration of
// +20 m/s^2, which no state of the model explains (the beta state sits on its
// 0.7 rad bound for 282 of 300 periods; probed over yaw rate, a_y and angle).
TEST(core_robustness, beta_is_not_valid_while_the_numeric_guard_clamps_it) {
  Params p = default_params();
  Estimator est;
  est.init(p);
  EstimatorInputs in;
  in.yaw_rate_valid = in.lat_accel_valid = in.long_accel_valid = in.steering_valid = true;
  for (int i = 0; i < 4; ++i) {
    in.wheel_speed_radps[i] = 20.0f / p.wheel.radius_m;
    in.wheel_speed_valid[i] = true;
    in.motor_current_a[i] = 5.0f;
    in.motor_current_valid[i] = true;
  }
  EstimatorOutputs out;
  std::uint64_t t = 0;
  auto step = [&] {
    t += 10000;
    in.time_us = t;
    est.step(in, out);
  };
  for (int k = 0; k < 200; ++k) step();
  CHECK_TRUE(out.status.flags.beta_valid);
  CHECK_FALSE(out.status.flags.numeric_guard);
  in.lat_accel_mps2 = 20.0f;
  in.road_wheel_angle_rad = -0.99f;
  int clamped_ticks = 0;
  int excluded_ticks = 0;
  int valid_while_clamped = 0;
  for (int k = 0; k < 300; ++k) {
    step();
    if (out.status.flags.numeric_guard &&
        std::fabs(out.beta_rad) >= kObserverBetaMax_rad - 1.0e-6f) {
      ++clamped_ticks;
      if (out.status.flags.beta_valid) ++valid_while_clamped;
    } else if (out.excluded_inputs != 0u) {
      ++excluded_ticks;  // the plausibility checks exclude such inputs first
      if (out.status.flags.beta_valid) ++valid_while_clamped;
    }
  }
  // The guard on beta's path, or (since docs/plausibility.md's checks) the
  // exclusion of the inputs that cause it, is active.
  CHECK(clamped_ticks + excluded_ticks >= 100);
  LONGS_EQUAL(0, valid_while_clamped);
  CHECK_FALSE(out.status.flags.beta_valid);
  in.lat_accel_mps2 = 0.0f;
  in.road_wheel_angle_rad = 0.0f;
  const std::uint64_t clear_us = t;
  // (Wait up to 1 s; the bound asserted is below: the yaw rate here repeats
  // bit for bit while the steering moves back, a stuck-check failure at the
  // clearing period itself, so its 0.5 s hysteresis counts from then.)
  while (!(out.status.flags.beta_valid && !out.status.flags.numeric_guard) &&
         t - clear_us < 1000000)
    step();
  CHECK_TRUE(out.status.flags.beta_valid);
  // 200 ms after the guard clears; an excluded input returns after its 0.5 s
  // hysteresis first (docs/plausibility.md).
  CHECK(t - clear_us <= (excluded_ticks > 0 ? 700000u : 200000u));
  for (int k = 0; k < 20; ++k) {
    step();
    CHECK_TRUE(out.status.flags.beta_valid);
  }
  DOUBLES_EQUAL(0.0, out.beta_rad, 0.0175);  // within 1 deg of the truth by then
}
