// Tests of the vehicle speed estimate.
#include <cmath>

#include "betamu/core/estimator.hpp"
#include "betamu/core/speed.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu;
using namespace betamu::core;

namespace {
constexpr float kR = 0.28f;
constexpr float kDt = 0.01f;

/// One period's raw inputs of the speed stage with their valid flags: step()
/// validates them as the estimator does (validate_inputs) and derives the
/// stage values (no offsets) before SpeedEstimator::step.
struct SpeedCase {
  float wheel_speed_radps[4] = {};
  bool wheel_speed_valid[4] = {};
  float wheel_torque_nm[4] = {};  ///< K_t i per wheel (sent as the motor current), N m
  float wheel_load_n[4] = {};     ///< vertical load per wheel (0: no slope-slip correction), N
  float ground_speed_mps = 0.0f;
  bool ground_speed_valid = false;
  float long_accel_mps2 = 0.0f;
  bool long_accel_valid = false;
  float yaw_rate_radps = 0.0f;
  bool yaw_rate_valid = false;
  float delta_rad = 0.0f;
  bool steering_valid = false;
};

SpeedCase rolling(float v, float torque_each, float yaw = 0.0f) {
  SpeedCase in;
  const float y[4] = {0.7f, -0.7f, 0.69f, -0.69f};
  for (int i = 0; i < 4; ++i) {
    in.wheel_speed_radps[i] = (v - yaw * y[i]) / kR;
    in.wheel_speed_valid[i] = true;
    in.wheel_torque_nm[i] = torque_each;
  }
  in.yaw_rate_radps = yaw;
  in.yaw_rate_valid = true;
  in.steering_valid = true;
  in.long_accel_valid = true;
  return in;
}
}  // namespace

TEST_GROUP(speed) {
  Params p = default_params();
  SpeedEstimator se;
  void setup() override { se.init(p, kDt); }
  void step(const SpeedCase& c) {
    EstimatorInputs in;
    for (int i = 0; i < 4; ++i) {
      in.wheel_speed_radps[i] = c.wheel_speed_radps[i];
      in.wheel_speed_valid[i] = c.wheel_speed_valid[i];
      in.motor_current_a[i] = c.wheel_torque_nm[i] / p.wheel.motor_torque_constant_nm_per_a;
      in.motor_current_valid[i] = true;
    }
    in.ground_speed_mps = c.ground_speed_mps;
    in.ground_speed_valid = c.ground_speed_valid;
    in.long_accel_mps2 = c.long_accel_mps2;
    in.long_accel_valid = c.long_accel_valid;
    in.yaw_rate_radps = c.yaw_rate_radps;
    in.yaw_rate_valid = c.yaw_rate_valid;
    in.road_wheel_angle_rad = c.delta_rad;
    in.steering_valid = c.steering_valid;
    Signals s = validate_inputs(in, p);
    zero_rejected(s);
    StageValues d;
    d.yaw_rate_radps = s.yaw_rate_radps;
    d.long_accel_mps2 = s.long_accel_mps2;
    for (int i = 0; i < 4; ++i) d.fz_n[i] = c.wheel_load_n[i];
    se.step(s, d, 0.0f);
  }
};

TEST(speed, ground_speed_present_and_absent) {
  p.inputs.ground_speed = true;
  se.init(p, kDt);
  SpeedCase in = rolling(20.0f, 0.0f);
  in.wheel_speed_radps[0] *= 1.2f;  // wheels disagree: GROUND_SPEED wins
  in.ground_speed_mps = 19.5f;
  in.ground_speed_valid = true;
  step(in);
  DOUBLES_EQUAL(19.5, se.speed_mps(), 0.0);
  CHECK(se.from_ground() && se.valid());
  // GROUND_SPEED lost: the wheels take over, without a jump.
  in = rolling(19.5f, 0.0f);
  for (int k = 0; k < 100; ++k) step(in);
  CHECK_FALSE(se.from_ground());
  CHECK(se.valid());
  DOUBLES_EQUAL(19.5, se.speed_mps(), 0.02);
  // Not fitted: a valid GROUND_SPEED frame is ignored.
  p.inputs.ground_speed = false;
  se.init(p, kDt);
  in = rolling(10.0f, 0.0f);
  in.ground_speed_mps = 30.0f;
  in.ground_speed_valid = true;
  for (int k = 0; k < 10; ++k) step(in);
  DOUBLES_EQUAL(10.0, se.speed_mps(), 0.01);
  CHECK_FALSE(se.from_ground());
}

TEST(speed, cornering_wheels_map_to_the_cg) {
  SpeedCase in = rolling(15.0f, 0.0f, 0.5f);
  for (int k = 0; k < 50; ++k) step(in);
  DOUBLES_EQUAL(15.0, se.speed_mps(), 0.01);
}

TEST(speed, one_wheel_spinning_under_traction) {
  float v = 10.0f;
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    v += 2.0f * kDt;
    SpeedCase in = rolling(v, 300.0f);
    in.long_accel_mps2 = 2.0f;
    if (k > 50) in.wheel_speed_radps[kRL] = v * (1.0f + 0.003f * float(k - 50)) / kR;  // up to +75 %
    step(in);
    worst = std::fmax(worst, std::fabs(se.speed_mps() - v));
  }
  CHECK(worst < 0.1);
}

TEST(speed, one_wheel_locked_under_braking) {
  float v = 25.0f;
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    v -= 5.0f * kDt;
    SpeedCase in = rolling(v, -250.0f);
    in.long_accel_mps2 = -5.0f;
    if (k > 30) in.wheel_speed_radps[kFR] = 0.0f;  // locked
    step(in);
    worst = std::fmax(worst, std::fabs(se.speed_mps() - v));
  }
  CHECK(worst < 0.1);
  // Locked while coasting (friction brake, no motor torque): the median.
  se.init(p, kDt);
  v = 20.0f;
  worst = 0.0;
  for (int k = 0; k < 200; ++k) {
    v -= 3.0f * kDt;
    SpeedCase in = rolling(v, 0.0f);
    in.long_accel_mps2 = -3.0f;
    if (k > 30) in.wheel_speed_radps[kRR] = 0.0f;
    step(in);
    worst = std::fmax(worst, std::fabs(se.speed_mps() - v));
  }
  CHECK(worst < 0.1);
}

TEST(speed, all_wheels_slipping_under_traction) {
  // All four wheels 15 % (and growing) faster than the ground while the car
  // accelerates at 3 m/s^2: the estimate follows integrated LongAccel.
  float v = 12.0f;
  double worst = 0.0, wheel_err = 0.0;
  int slipping = 0;
  for (int k = 0; k < 200; ++k) {
    v += 3.0f * kDt;
    SpeedCase in = rolling(v, 400.0f);
    in.long_accel_mps2 = 3.0f;
    if (k > 20) {
      for (int i = 0; i < 4; ++i) in.wheel_speed_radps[i] *= 1.15f + 0.001f * float(k);
    }
    step(in);
    worst = std::fmax(worst, std::fabs(se.speed_mps() - v));
    wheel_err = std::fmax(wheel_err, std::fabs(in.wheel_speed_radps[0] * kR - v));
    slipping += se.wheels_slipping() ? 1 : 0;
  }
  // Wheels alone are 2 m/s or more off.
  // The estimate creeps towards the wheels with speed_slip_tau (10 s) only.
  CHECK(wheel_err > 2.0);
  CHECK(worst < 0.7);
  CHECK(slipping > 150);
}

TEST(speed, reversing_is_negative) {
  for (int k = 0; k < 100; ++k) {
    SpeedCase in = rolling(-3.0f, -50.0f);
    step(in);
  }
  DOUBLES_EQUAL(-3.0, se.speed_mps(), 0.01);
  CHECK(se.valid());
}

TEST(speed, no_source_is_invalid_and_nan_is_ignored) {
  SpeedCase in = rolling(10.0f, 0.0f);
  step(in);
  CHECK(se.valid());
  for (int i = 0; i < 4; ++i) in.wheel_speed_valid[i] = false;
  step(in);
  CHECK_FALSE(se.valid());
  in = rolling(10.0f, 0.0f);
  in.wheel_speed_radps[0] = NAN;
  in.wheel_speed_radps[1] = INFINITY;
  in.long_accel_mps2 = NAN;
  in.yaw_rate_radps = NAN;
  for (int k = 0; k < 20; ++k) step(in);
  CHECK(se.valid());
  CHECK(std::isfinite(se.speed_mps()));
  DOUBLES_EQUAL(10.0, se.speed_mps(), 0.05);
}

TEST(speed, slip_reference_speed_of_a_wheel) {
  // Rear right wheel in a left turn runs faster than the CG by r * t/2.
  DOUBLES_EQUAL(10.0 + 0.5 * 0.69, wheel_ground_speed(p, kRR, 10.0f, 0.0f, 0.5f, 0.0f), 1e-5);
  DOUBLES_EQUAL(10.0 * std::cos(0.2) + (1.0 + 0.5 * 1.05) * std::sin(0.2) - 0.5 * 0.7 * std::cos(0.2),
                wheel_ground_speed(p, kFL, 10.0f, 1.0f, 0.5f, 0.2f), 1e-4);
}

// Each wheel's speed is corrected by the slip its torque makes on the tire's
// linear slope before it serves as the reference (speed.hpp): in the slip
// ratio's terms r omega = V / (1 - s) driving and r omega = V (1 + s)
// braking (s < 0). Wheels made that way from
// V = 20 m/s at rho = +-0.05 (below the 8 % share that switches to the
// integrated acceleration) must read 20 m/s, not 20 (1 +- 0.0025).
TEST(speed, slope_slip_of_the_wheel_torque_is_removed_driving_and_braking) {
  for (double rho : {0.05, -0.05}) {
    se.init(p, kDt);
    const double fz = 1400.0 * 9.80665 / 4.0;
    const double rho_tire = rho - double(p.observer.rolling_resistance);  // the tire's own force
    const double s = rho_tire / double(p.tire.longitudinal_stiffness);
    const double v = 20.0;
    const double rw = s >= 0.0 ? v / (1.0 - s) : v * (1.0 + s);
    SpeedCase in = rolling(float(v), float(rho * fz * kR));
    for (int i = 0; i < 4; ++i) {
      in.wheel_speed_radps[i] = float(rw / kR);
      in.wheel_load_n[i] = float(fz);
    }
    for (int k = 0; k < 200; ++k) step(in);
    DOUBLES_EQUAL(v, se.speed_mps(), 2e-4 * v);
    CHECK(std::fabs(rw - v) > 0.0015 * v);  // the case needs the correction (10 x the tolerance)
  }
}

// The audit's lock-out (docs/observer.md, "One step", item 4): coasting on
// four agreeing wheels, LongAccel reads 15 m/s^2 for 0.3 s (a value the
// magnitude check lets through). Before, any disagreement while coasting
// counted as slip and the speed stayed 10 % off for 23 s; now four agreeing
// free-rolling wheels are the speed: within 10 % + 0.5 m/s 0.3 s after the
// spike ends, within 0.05 m/s after 1 s.
TEST(speed, four_agreeing_free_rolling_wheels_are_never_locked_out) {
  SpeedCase in = rolling(20.0f, 0.0f);
  for (int k = 0; k < 100; ++k) step(in);
  for (int k = 0; k < 30; ++k) {
    in.long_accel_mps2 = 15.0f;
    step(in);
  }
  in.long_accel_mps2 = 0.0f;
  for (int k = 0; k < 30; ++k) step(in);
  CHECK(std::fabs(se.speed_mps() - 20.0f) < 0.1f * 20.0f + 0.5f);
  for (int k = 0; k < 70; ++k) step(in);
  DOUBLES_EQUAL(20.0, se.speed_mps(), 0.05);
  // Wheel speeds reading 0 at power-up (the first 50 ms), then 13.86 m/s:
  // the speed is 13.86 within 1 s (before: 3.35 m/s).
  se.init(p, kDt);
  in = rolling(0.0f, 0.0f);
  for (int k = 0; k < 5; ++k) step(in);
  in = rolling(13.86f, 0.0f);
  for (int k = 0; k < 100; ++k) step(in);
  DOUBLES_EQUAL(13.86, se.speed_mps(), 0.05);
}

// Under traction a reference beyond the tolerance is followed after at most
// T_lock = kSpeedLockMax_s: a LongAccel reading 2 m/s^2 low (the integration
// falling behind four wheels that all drive with 10 % of the weight).
TEST(speed, under_traction_the_integration_is_followed_for_at_most_t_lock) {
  const float torque = 0.1f * p.vehicle.mass_kg * 9.80665f * p.wheel.radius_m / 4.0f;
  SpeedCase in = rolling(20.0f, torque);
  for (int k = 0; k < 100; ++k) step(in);
  in.long_accel_mps2 = -2.0f;  // the car holds 20 m/s, LongAccel says it slows
  // The integration leaves the tolerance (0.3 + 3 % = 0.9 m/s) after about
  // 0.45 s, is followed for T_lock more (to about 20 - 4.9 m/s), then the
  // wheels pull it back and it stays within the tolerance plus one period's
  // drift: at most 3 s off by more than 1 m/s, never again after.
  float worst_after = 0.0f;
  for (int k = 0; k < 1000; ++k) {
    step(in);
    if (static_cast<float>(k) * kDt > 0.45f + kSpeedLockMax_s + 0.5f) {
      worst_after = std::fmax(worst_after, std::fabs(se.speed_mps() - 20.0f));
    }
  }
  CHECK(worst_after < 1.0f);
}
