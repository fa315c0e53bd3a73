// Tests of the plausibility checks (firmware/core/plausibility.hpp,
// docs/plausibility.md), one rule at a time on synthetic straight driving.
#include "betamu/core/plausibility.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "betamu/core/estimator.hpp"

#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::core;

namespace {
constexpr float kV = 20.0f;  ///< straight driving speed, m/s

/// One period's inputs of Plausibility::step: the validated signals and
/// the previous period's speed estimate.
struct Period : Signals {
  float speed_mps = 0.0f;  ///< the speed estimate of the previous period, m/s
  bool speed_ok = false;
};

struct Drive {
  betamu::Params p = betamu::default_params();
  Plausibility pl;
  std::uint32_t k = 0;
  Drive() { pl.init(p, 0.01f); }
  /// Straight driving at kV with a small deterministic dither on every
  /// sensor (a real sensor's noise: no value repeats).
  Period clean() {
    const float d = 0.001f * static_cast<float>((k * 7u) % 11u);  // 0 .. 0.01
    Period in;
    in.yaw_rate_radps = 0.1f * d;
    in.yaw_rate_ok = true;
    in.lat_accel_mps2 = d;
    in.lat_accel_ok = true;
    in.long_accel_mps2 = d;
    in.long_accel_ok = true;
    in.delta_rad = 0.0f;
    in.steering_ok = true;
    for (int i = 0; i < 4; ++i) {
      in.wheel_speed_radps[i] = kV / p.wheel.radius_m + d;
      in.wheel_speed_ok[i] = true;
      in.motor_current_a[i] = 10.0f / p.wheel.motor_torque_constant_nm_per_a;  // 10 N m
      in.motor_current_ok[i] = true;
    }
    in.ground_speed_mps = kV + d;
    in.ground_speed_ok = true;
    in.speed_mps = kV;
    in.speed_ok = true;
    return in;
  }
  std::uint16_t step(const Period& in) {
    ++k;
    return pl.step(in, in.speed_mps, in.speed_ok);
  }
  void run_clean(int n) {
    for (int i = 0; i < n; ++i) LONGS_EQUAL(0, step(clean()));
  }
};
}  // namespace

TEST_GROUP(plausibility){};

TEST(plausibility, clean_driving_excludes_nothing) {
  Drive d;
  d.run_clean(1000);
}

TEST(plausibility, long_accel_beyond_mu_max_g_is_excluded_at_once_and_returns_after_0_5_s) {
  Drive d;
  d.run_clean(100);
  for (int i = 0; i < 30; ++i) {  // 32.767 m/s^2 for 0.3 s (the audit's case)
    Period in = d.clean();
    in.long_accel_mps2 = 32.767f;
    LONGS_EQUAL(kExLongAccel, d.step(in));
  }
  // Back: the step down is no rate violation (the value held 30 periods:
  // the allowance is 30 x 4 m/s^2), so the last failure was the last
  // 32.767 sample; excluded for the next 49 periods, back at the 50th.
  int excluded = 0;
  for (int i = 0; i < 100; ++i) {
    if ((d.step(d.clean()) & kExLongAccel) != 0u) ++excluded;
  }
  LONGS_EQUAL(49, excluded);
}

TEST(plausibility, a_wheel_jumping_to_zero_is_a_rate_violation) {
  Drive d;
  d.run_clean(100);
  Period in = d.clean();
  in.wheel_speed_radps[0] = 0.0f;  // FL from 71 rad/s to 0 in 10 ms
  LONGS_EQUAL(kExWheel(0), d.step(in) & kExWheelAny);
}

TEST(plausibility, ground_speed_off_the_four_free_rolling_wheels_is_excluded_after_0_1_s) {
  Drive d;
  d.run_clean(100);
  int first = -1;
  for (int i = 0; i < 40; ++i) {
    Period in = d.clean();
    // Ramp off slowly (0.2 m/s per period: no rate violation) to 1.2 x the wheels.
    in.ground_speed_mps = kV * (1.0f + 0.01f * static_cast<float>(i < 20 ? i : 20));
    if ((d.step(in) & kExGroundSpeed) != 0u && first < 0) first = i;
  }
  // The error exceeds 0.5 m/s + 10 % = 2.5 m/s from i = 13 (2.6 m/s); 10
  // periods of persistence: excluded at i = 22.
  LONGS_EQUAL(22, first);
}

TEST(plausibility, a_value_that_repeats_while_the_steering_moves_is_stuck) {
  Drive d;
  d.run_clean(100);
  int first = -1;
  for (int i = 0; i < 30; ++i) {
    Period in = d.clean();
    in.delta_rad = 0.002f * static_cast<float>(i);  // steering: 0.01 rad after 5 periods
    in.yaw_rate_radps = 0.0123f;
    if ((d.step(in) & kExYawRate) != 0u && first < 0) first = i;
  }
  LONGS_EQUAL(14, first);  // the 15th identical sample
  // Straight ahead with the steering held, a constant yaw rate is no fault.
  Drive h;
  h.run_clean(100);
  for (int i = 0; i < 100; ++i) {
    Period in = h.clean();
    in.yaw_rate_radps = 0.0123f;
    LONGS_EQUAL(0, h.step(in));
  }
  // At standstill a repeated value is no fault.
  Drive s;
  for (int i = 0; i < 100; ++i) {
    Period in = s.clean();
    in.speed_mps = 0.0f;
    in.yaw_rate_radps = 0.0f;
    for (int w = 0; w < 4; ++w) in.wheel_speed_radps[w] = 0.0f;
    in.ground_speed_mps = 0.0f;
    LONGS_EQUAL(0, s.step(in));
  }
}

// Garbage in, then clean input: the estimator regains BetaValid (the audit's
// fuzzed runs: 38 % never did within 5 s, the speed locked on a wrong value).
// 50 seeds of 1 s of random inputs (any float bit pattern, random validity)
// followed by 5 s of clean straight driving at 20 m/s: BetaValid back within
// the hysteresis 0.5 s + 0.2 s, the speed within 0.5 m/s and beta within
// 1 deg of the truth (0) at the end.

namespace {
std::uint32_t xorshift(std::uint32_t& s) {
  s ^= s << 13;
  s ^= s >> 17;
  s ^= s << 5;
  return s;
}
float any_float(std::uint32_t& s) {
  const std::uint32_t r = xorshift(s);
  switch (r % 4u) {
    case 0: {
      float f;
      const std::uint32_t bits = xorshift(s);
      std::memcpy(&f, &bits, sizeof f);
      return f;  // any bit pattern: NaN, Inf, denormals, huge values
    }
    case 1: return static_cast<float>(static_cast<std::int32_t>(xorshift(s) % 200001u) - 100000) * 0.01f;
    case 2: return static_cast<float>(static_cast<std::int32_t>(xorshift(s) % 2001u) - 1000) * 0.01f;
    default: return 0.0f;
  }
}
}  // namespace

TEST(plausibility, beta_valid_returns_after_garbage_input) {
  static Estimator est;  // large: not on the stack
  const betamu::Params p = betamu::default_params();
  int worst_ticks = 0;
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    est.init(p);
    std::uint32_t s = seed * 2654435761u;
    EstimatorInputs in;
    EstimatorOutputs out;
    std::uint64_t t = 0;
    for (int k = 0; k < 100; ++k) {
      in = EstimatorInputs{};
      in.time_us = (t += 10000);
      in.yaw_rate_radps = any_float(s);
      in.lat_accel_mps2 = any_float(s);
      in.long_accel_mps2 = any_float(s);
      in.road_wheel_angle_rad = any_float(s);
      in.yaw_rate_valid = (xorshift(s) & 1u) != 0u;
      in.lat_accel_valid = (xorshift(s) & 1u) != 0u;
      in.long_accel_valid = (xorshift(s) & 1u) != 0u;
      in.steering_valid = (xorshift(s) & 1u) != 0u;
      for (int i = 0; i < 4; ++i) {
        in.wheel_speed_radps[i] = any_float(s);
        in.wheel_speed_valid[i] = (xorshift(s) & 1u) != 0u;
        in.motor_current_a[i] = any_float(s);
        in.motor_current_valid[i] = (xorshift(s) & 1u) != 0u;
      }
      est.step(in, out);
    }
    int first_valid = -1;
    for (int k = 0; k < 500; ++k) {
      const float d = 0.001f * static_cast<float>((k * 7) % 11);  // sensor dither
      in = EstimatorInputs{};
      in.time_us = (t += 10000);
      in.yaw_rate_radps = 0.1f * d;
      in.lat_accel_mps2 = d;
      in.long_accel_mps2 = d;
      in.yaw_rate_valid = in.lat_accel_valid = in.long_accel_valid = in.steering_valid = true;
      for (int i = 0; i < 4; ++i) {
        in.wheel_speed_radps[i] = 20.0f / p.wheel.radius_m + d;
        in.wheel_speed_valid[i] = true;
        in.motor_current_a[i] = 5.0f;
        in.motor_current_valid[i] = true;
      }
      est.step(in, out);
      if (out.status.flags.beta_valid && first_valid < 0) first_valid = k;
      if (first_valid >= 0) CHECK_TEXT(out.status.flags.beta_valid, "BetaValid dropped again");
    }
    CHECK_TEXT(first_valid >= 0 && first_valid <= 70, std::to_string(seed).c_str());
    worst_ticks = first_valid > worst_ticks ? first_valid : worst_ticks;
    DOUBLES_EQUAL(20.0, out.speed_mps, 0.5);
    DOUBLES_EQUAL(0.0, out.beta_rad, 1.0 * 3.14159265 / 180.0);
  }
  std::printf("\n  garbage then clean: BetaValid back after at most %d periods\n", worst_ticks);
}

// The lateral-velocity bound (docs/plausibility.md, "a_y vs v r integrated"):
// integral (a_y - v r) dt = v_y(t1) - v_y(t0), |v_y| <= tan(0.35) v + l_r |r|
// at each end. The analytic detection time of a bias b of a_y on a straight
// at v: T = E / (b - 1.01 - 0.14 |a_y|) with E = 2 tan(0.35) v (+ the
// latency term 2 x 0.02 |a_y|), plus up to one block (0.1 s) of alignment
// and the 0.1 s persistence.
namespace {
// Straight driving while accelerating at 1.5 m/s^2 with driven wheels: the
// quasi-steady a_y = v r rule (|a_x| < 1 m/s^2) and the wheel cross-checks
// stay out, only the lateral-velocity bound sees an a_y bias.
Period accelerating(Drive& d, float ay_bias) {
  Period in = d.clean();
  in.lat_accel_mps2 += ay_bias;
  in.long_accel_mps2 += 1.5f;
  for (int k = 0; k < 4; ++k) in.motor_current_a[k] = 400.0f / d.p.wheel.motor_torque_constant_nm_per_a;  // 400 N m
  return in;
}
double vy_detect_time_s(double bias, double v) {
  const double e = 2.0 * std::tan(0.35) * v + 2.0 * 0.02 * bias;
  return e / (bias - 1.01 - 0.14 * bias);
}
}  // namespace

TEST(plausibility, a_lat_accel_bias_accumulates_past_the_lateral_velocity_bound) {
  Drive d;
  for (int i = 0; i < 100; ++i) LONGS_EQUAL(0, d.step(accelerating(d, 0.0f)));
  int first = -1;
  std::uint16_t mask = 0;
  for (int i = 0; i < 800 && first < 0; ++i) {
    mask = d.step(accelerating(d, 5.0f));  // a +5 m/s^2 bias on a straight at 20 m/s
    if ((mask & kExLatAccel) != 0u) first = i;
  }
  const double t = 0.01 * first;
  const double expect = vy_detect_time_s(5.0, kV);  // 4.47 s
  std::printf("\na_y +5 m/s^2 at 20 m/s: detected after %.2f s (analytic %.2f s + <= 0.2 s)\n", t, expect);
  CHECK(first >= 0);
  CHECK(t >= expect - 0.02 && t <= expect + 0.22);
  // a_y and the yaw rate cannot be told apart by this rule: both excluded.
  LONGS_EQUAL(kExLatAccel | kExYawRate, mask & (kExLatAccel | kExYawRate));
  // Below the rule's disturbance allowance (1.01 + 0.14 |a_y| per second)
  // plus what the 10 s window leaves, nothing accumulates: +2 m/s^2 for
  // 10 s is not detected (T would be 18.6 s).
  Drive d2;
  for (int i = 0; i < 1000; ++i) {
    LONGS_EQUAL(0, d2.step(accelerating(d2, 2.0f)));
  }
}

// A slalom with 0.2 rad of body slip (far beyond a road car's 2-4 deg in a
// lane change) and |a_y - v r| up to 7.5 m/s^2 at any instant: the integral
// is v delta beta, inside the bound, so nothing is excluded in 20 s; the same
// slalom with a +4 m/s^2 a_y bias is excluded within 10 s.
TEST(plausibility, a_slalom_at_large_slip_stays_inside_the_lateral_velocity_bound) {
  for (float bias : {0.0f, 4.0f}) {
    Drive d;
    const float L = d.p.vehicle.cg_to_front_axle_m + d.p.vehicle.cg_to_rear_axle_m;
    const float w = 2.0f * 3.14159265f * 0.3f;  // 0.3 Hz, rad/s
    int first = -1;
    for (int i = 0; i < 2000; ++i) {
      const float t = 0.01f * static_cast<float>(i);
      Period in = d.clean();
      const float r = 0.2f * std::sin(w * t);
      const float beta_dot = 0.2f * w * std::cos(w * t + 1.0f);  // beta = 0.2 sin(w t + 1)
      in.yaw_rate_radps = r + 0.001f * static_cast<float>(i % 3);
      in.lat_accel_mps2 = kV * (beta_dot + r) + bias + 0.01f * static_cast<float>(i % 5);
      in.delta_rad = L * r / kV + 0.0001f * static_cast<float>(i % 2);
      // Driven wheels (400 N m each, above the free-rolling share): the
      // wheel cross-checks stay out of this test.
      for (int k = 0; k < 4; ++k) in.motor_current_a[k] = 400.0f / d.p.wheel.motor_torque_constant_nm_per_a;  // 400 N m
      const std::uint16_t m = d.step(in);
      if (bias == 0.0f) {
        LONGS_EQUAL(0, m);
      } else if ((m & kExLatAccel) != 0u && first < 0) {
        first = i;
      }
    }
    if (bias != 0.0f) {
      std::printf("\nslalom, a_y +4 m/s^2: detected after %.2f s\n", 0.01 * first);
      CHECK(first > 0 && first < 1000);
    }
  }
}

// The one-period spike thresholds docs/plausibility.md ("Detection limits")
// states for the default car: yaw rate 0.30 rad/s (28 rad/s^2 x 10 ms +
// 0.02), steering 0.33 rad at the handwheel (25 rad/s / 15 x 10 ms + 0.005 rad
// at the road wheel), LongAccel 4.5 m/s^2 (400 m/s^3 x 10 ms + 0.5): a step
// just below passes, one just above is excluded in the same period.
TEST(plausibility, one_period_spike_thresholds_of_the_default_car) {
  const float ratio = betamu::default_params().vehicle.steering_ratio;
  struct Case {
    std::uint16_t bit;
    float below, above;
  };
  const Case cases[] = {{kExYawRate, 0.295f, 0.31f},
                        {kExSteering, 0.32f / ratio, 0.335f / ratio},
                        {kExLongAccel, 4.45f, 4.55f}};
  for (const Case& c : cases) {
    for (bool big : {false, true}) {
      Drive d;
      // Every signal changes each period (a held value's allowance grows with
      // the periods since its last change).
      for (int i = 0; i < 20; ++i) {
        Period w = d.clean();
        w.delta_rad = 0.0001f * static_cast<float>(i % 2);
        LONGS_EQUAL(0, d.step(w));
      }
      Period in = d.clean();
      in.delta_rad = 0.0001f;  // the last was 0 (i = 19)
      const float s = big ? c.above : c.below;
      if (c.bit == kExYawRate) in.yaw_rate_radps += s;
      if (c.bit == kExSteering) in.delta_rad += s;
      if (c.bit == kExLongAccel) in.long_accel_mps2 += s;
      LONGS_EQUAL(big ? c.bit : 0, d.step(in) & c.bit);
    }
  }
}
