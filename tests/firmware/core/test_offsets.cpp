// Tests of the sensor-offset estimation: a 0.01 rad/s gyro bias and a
// 0.1 m/s^2 lateral accelerometer offset, with and without compensation.
#include <cmath>
#include <cstdio>

#include "betamu/core/estimator.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"
#include "test_vehicle.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu;
using namespace betamu::core;
using testveh::kDeg;

namespace {
constexpr double kGyroBias = 0.01;  // rad/s
constexpr double kLatBias = 0.1;    // m/s^2

struct DriftResult {
  double kin_drift_deg = 0.0;   // max |beta_kinematic - beta| while valid
  double obs_err_deg = 0.0;     // max |beta_hat - beta| while valid
  float gyro_offset = 0.0f, lat_offset = 0.0f;
};

// 3 s standstill, 10 s accelerating at 2 m/s^2 to 20 m/s, 10 s in a
// 4 m/s^2 corner, 5 s straight.
DriftResult drive_with_offsets(bool compensate) {
  Params p = default_params();
  p.observer.offset_estimation = compensate;
  testveh::Vehicle car(p, 0.9);
  car.vx = 0.0;
  const double d = testveh::steady_corner_delta(p, 0.9, 20.0, 4.0);
  Estimator est;
  est.init(p);
  EstimatorOutputs out;
  DriftResult r;
  std::uint64_t t = 0;
  for (int k = 0; k < 2800; ++k) {
    const double tk = k * 0.01;
    car.accel = (tk >= 3.0 && tk < 13.0) ? 2.0 : 0.0;
    car.delta = (tk >= 13.0 && tk < 23.0) ? d * std::fmin(1.0, (tk - 13.0) / 1.0) : 0.0;
    for (int j = 0; j < 10; ++j) car.step(0.001);
    t += 10000;
    EstimatorInputs in = car.sample(t);
    in.yaw_rate_radps += float(kGyroBias);
    in.lat_accel_mps2 += float(kLatBias);
    est.step(in, out);
    if (out.status.flags.beta_valid && car.vx > 5.0) {
      r.kin_drift_deg = std::fmax(r.kin_drift_deg, std::fabs(out.beta_kinematic_rad - car.beta()) * kDeg);
      r.obs_err_deg = std::fmax(r.obs_err_deg, std::fabs(out.beta_rad - car.beta()) * kDeg);
    }
  }
  r.gyro_offset = out.yaw_rate_offset_radps;
  r.lat_offset = out.lat_accel_offset_mps2;
  return r;
}
}  // namespace

TEST_GROUP(offsets){};

TEST(offsets, drift_without_and_bound_with_compensation) {
  const DriftResult off = drive_with_offsets(false);
  const DriftResult on = drive_with_offsets(true);
  std::printf("\n  gyro bias 0.01 rad/s, lateral offset 0.1 m/s^2 over a 25 s drive:"
              "\n    uncompensated: kinematic beta drifts %.2f deg, observer beta error max %.3f deg"
              "\n    compensated:   kinematic beta drifts %.3f deg, observer beta error max %.3f deg"
              " (offsets estimated %.4f rad/s, %.3f m/s^2)\n",
              off.kin_drift_deg, off.obs_err_deg, on.kin_drift_deg, on.obs_err_deg, on.gyro_offset,
              on.lat_offset);
  CHECK(off.kin_drift_deg > 3.0);
  CHECK(on.kin_drift_deg < 0.3);
  CHECK(on.obs_err_deg < 0.2);
  CHECK(on.obs_err_deg < off.obs_err_deg);
  DOUBLES_EQUAL(kGyroBias, on.gyro_offset, 0.0005);
  DOUBLES_EQUAL(kLatBias, on.lat_offset, 0.005);
  DOUBLES_EQUAL(0.0, off.gyro_offset, 0.0);
}

TEST(offsets, learned_while_driving_straight) {
  // No standstill: the offsets are learned on the straight (tau 30 s).
  Params p = default_params();
  testveh::Vehicle car(p, 0.9);
  car.vx = 20.0;
  Estimator est;
  est.init(p);
  EstimatorOutputs out;
  std::uint64_t t = 0;
  for (int k = 0; k < 9000; ++k) {
    for (int j = 0; j < 10; ++j) car.step(0.001);
    t += 10000;
    EstimatorInputs in = car.sample(t);
    in.yaw_rate_radps += float(kGyroBias);
    in.lat_accel_mps2 += float(kLatBias);
    est.step(in, out);
  }
  std::printf("\n  after 90 s straight: %.4f rad/s, %.4f m/s^2\n", out.yaw_rate_offset_radps,
              out.lat_accel_offset_mps2);
  DOUBLES_EQUAL(kGyroBias, out.yaw_rate_offset_radps, 0.001);
  DOUBLES_EQUAL(kLatBias, out.lat_accel_offset_mps2, 0.01);
  CHECK(std::fabs(out.beta_rad - car.beta()) * kDeg < 0.05);
}

TEST(offsets, nothing_learned_in_a_corner_or_from_nan) {
  Params p = default_params();
  const double d = testveh::steady_corner_delta(p, 0.9, 20.0, 5.0);
  testveh::Vehicle car(p, 0.9);
  car.vx = 20.0;
  car.delta = d;
  car.settle(5.0);
  Estimator est;
  est.init(p);
  EstimatorOutputs out;
  std::uint64_t t = 0;
  for (int k = 0; k < 2000; ++k) {
    for (int j = 0; j < 10; ++j) car.step(0.001);
    t += 10000;
    EstimatorInputs in = car.sample(t);
    if (k % 7 == 0) in.yaw_rate_radps = NAN;
    est.step(in, out);
  }
  DOUBLES_EQUAL(0.0, out.yaw_rate_offset_radps, 0.0);
  DOUBLES_EQUAL(0.0, out.lat_accel_offset_mps2, 0.0);
}
