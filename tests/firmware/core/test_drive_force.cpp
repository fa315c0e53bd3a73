// Tests of the driving-force stage (firmware/core/src/drive_force.cpp)
// against analytic answers: F_x = (K_t i - J_w omega') / r once the low-pass
// has settled, its validity flags, its bound, and the direct yaw moment of the
// four longitudinal forces (ISO 8855: positive counter-clockwise seen from
// above).
#include <cmath>

#include "betamu/core/drive_force.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu;
using namespace betamu::core;

namespace {
constexpr float kDt_s = 0.01f;  // control period, s

// Wheel numbers unlike the default vehicle's: K_t 2.5 N m/A, J_w 1.2 kg m^2,
// r 0.30 m.
Params wheel() {
  Params p = default_params();
  p.wheel.motor_torque_constant_nm_per_a = 2.5f;
  p.wheel.inertia_kgm2 = 1.2f;
  p.wheel.radius_m = 0.30f;
  p.observer.force_filter_hz = 10.0f;
  return p;
}

struct Run {
  float current_a[4] = {};
  bool current_ok[4] = {true, true, true, true};
  float omega_radps[4] = {};
  bool omega_ok[4] = {true, true, true, true};
};
}  // namespace

TEST_GROUP(drive_force) {};

// Constant current, constant wheel speed: K_t i / r = 2.5 x 100 / 0.3 = 833.3 N
// from the first period on (the filter starts at its first input).
TEST(drive_force, steady_current_gives_torque_over_radius) {
  DriveForceObserver obs;
  obs.init(wheel(), kDt_s);
  Run r;
  for (int i = 0; i < 4; ++i) {
    r.current_a[i] = 100.0f;
    r.omega_radps[i] = 50.0f;
  }
  for (int k = 0; k < 200; ++k) {
    obs.step(r.current_a, r.current_ok, r.omega_radps, r.omega_ok);
    for (int i = 0; i < 4; ++i) {
      DOUBLES_EQUAL(2.5 * 100.0 / 0.30, obs.force_n(i), 0.01);
      CHECK(obs.valid(i));
    }
  }
}

// A constant wheel acceleration omega' = 5 rad/s^2 takes J_w omega' = 6 N m of
// the motor's torque: F_x -> (250 - 6) / 0.3 = 813.3 N once the 10 Hz
// low-pass has settled (2 s = 20 time constants of 16 ms).
TEST(drive_force, wheel_acceleration_takes_its_inertia_torque) {
  DriveForceObserver obs;
  obs.init(wheel(), kDt_s);
  Run r;
  for (int k = 0; k < 200; ++k) {
    for (int i = 0; i < 4; ++i) {
      r.current_a[i] = 100.0f;
      r.omega_radps[i] = 20.0f + 5.0f * kDt_s * static_cast<float>(k);
    }
    obs.step(r.current_a, r.current_ok, r.omega_radps, r.omega_ok);
  }
  for (int i = 0; i < 4; ++i) {
    DOUBLES_EQUAL((2.5 * 100.0 - 1.2 * 5.0) / 0.30, obs.force_n(i), 0.05);
  }
}

// Validity: an invalid current gives F_x = 0, not valid; an invalid wheel
// speed leaves the torque term (valid, never full); full needs three periods
// with a known wheel acceleration (the fourth period after the start).
TEST(drive_force, validity_flags) {
  DriveForceObserver obs;
  obs.init(wheel(), kDt_s);
  Run r;
  for (int i = 0; i < 4; ++i) {
    r.current_a[i] = 40.0f;
    r.omega_radps[i] = 10.0f;
  }
  r.current_ok[1] = false;
  r.omega_ok[2] = false;
  for (int k = 1; k <= 10; ++k) {
    obs.step(r.current_a, r.current_ok, r.omega_radps, r.omega_ok);
    CHECK_EQUAL(k >= 4, obs.full(0));
    DOUBLES_EQUAL(0.0, obs.force_n(1), 0.0);
    CHECK_FALSE(obs.valid(1));
    CHECK_FALSE(obs.full(1));
    CHECK(obs.valid(2));
    CHECK_FALSE(obs.full(2));
    DOUBLES_EQUAL(2.5 * 40.0 / 0.30, obs.force_n(2), 0.01);
  }
  // A NaN current counts as invalid.
  r.current_ok[1] = true;
  r.current_a[3] = std::nanf("");
  obs.step(r.current_a, r.current_ok, r.omega_radps, r.omega_ok);
  CHECK_FALSE(obs.valid(3));
  DOUBLES_EQUAL(0.0, obs.force_n(3), 0.0);
  CHECK(obs.valid(1));
}

// |F_x| is bounded to kDriveForceMax_n (30 kN per wheel).
TEST(drive_force, force_is_bounded) {
  DriveForceObserver obs;
  obs.init(wheel(), kDt_s);
  Run r;
  r.current_a[0] = 1.0e5f;
  r.current_a[1] = -1.0e5f;
  obs.step(r.current_a, r.current_ok, r.omega_radps, r.omega_ok);
  DOUBLES_EQUAL(kDriveForceMax_n, obs.force_n(0), 0.0);
  DOUBLES_EQUAL(-kDriveForceMax_n, obs.force_n(1), 0.0);
}

// N = sum x F_y - y F_x: rear RL -500 N, RR +500 N on a 1.48 m track:
// 1000 x 0.74 = 740 N m (turning left, positive). Front 1000 N each, steered
// delta = 0.1 rad: their lateral components act l_f ahead of the CG:
// 2000 x 1.10 x sin 0.1 = 219.6 N m; the difference term vanishes.
TEST(drive_force, direct_yaw_moment_of_the_wheel_forces) {
  Params p = wheel();
  p.vehicle.track_front_m = 1.50f;
  p.vehicle.track_rear_m = 1.48f;
  p.vehicle.cg_to_front_axle_m = 1.10f;
  const float rear_pair[4] = {0.0f, 0.0f, -500.0f, 500.0f};
  DOUBLES_EQUAL(740.0, direct_yaw_moment(p, rear_pair, 0.0f), 1e-3);
  const float front_pair[4] = {1000.0f, 1000.0f, 0.0f, 0.0f};
  DOUBLES_EQUAL(2000.0 * 1.10 * std::sin(0.1), direct_yaw_moment(p, front_pair, 0.1f), 1e-2);
  // FR pushing harder than FL, straight: (F_FR - F_FL) t_f / 2.
  const float front_diff[4] = {200.0f, 600.0f, 0.0f, 0.0f};
  DOUBLES_EQUAL(400.0 * 0.75, direct_yaw_moment(p, front_diff, 0.0f), 1e-3);
  // A non-finite steering angle counts as straight.
  DOUBLES_EQUAL(400.0 * 0.75, direct_yaw_moment(p, front_diff, std::nanf("")), 1e-3);
}

// The rolling-resistance share f_r is signed with the rotation.
TEST(drive_force, rolling_resistance_share_opposes_the_rotation) {
  Params p = wheel();
  p.observer.rolling_resistance = 0.015f;
  DOUBLES_EQUAL(0.015, rolling_resistance_share(p, 30.0f), 1e-7);
  DOUBLES_EQUAL(-0.015, rolling_resistance_share(p, -30.0f), 1e-7);
}
