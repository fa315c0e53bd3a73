// Tests of firmware/params: the built-in defaults are the default vehicle of
// docs/vehicle-file.md and the documented observer defaults.
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

#include <cstring>

#include <CppUTest/TestHarness.h>

TEST_GROUP(params){};

TEST(params, default_vehicle_is_the_spec_vehicle) {
  constexpr betamu::Params p = betamu::default_params();
  STRCMP_EQUAL("compact-4wm-ev", p.name);
  DOUBLES_EQUAL(1400.0, p.vehicle.mass_kg, 0.0);
  DOUBLES_EQUAL(1900.0, p.vehicle.yaw_inertia_kgm2, 0.0);
  DOUBLES_EQUAL(1.05, p.vehicle.cg_to_front_axle_m, 1e-7);
  DOUBLES_EQUAL(1.25, p.vehicle.cg_to_rear_axle_m, 1e-7);
  DOUBLES_EQUAL(1.40, p.vehicle.track_front_m, 1e-7);
  DOUBLES_EQUAL(1.38, p.vehicle.track_rear_m, 1e-7);
  DOUBLES_EQUAL(0.55, p.vehicle.cg_height_m, 1e-7);
  DOUBLES_EQUAL(15.0, p.vehicle.steering_ratio, 0.0);
  DOUBLES_EQUAL(0.28, p.wheel.radius_m, 1e-7);
  DOUBLES_EQUAL(1.0, p.wheel.inertia_kgm2, 0.0);
  DOUBLES_EQUAL(2.0, p.wheel.motor_torque_constant_nm_per_a, 0.0);
  DOUBLES_EQUAL(35000.0, p.tire.cornering_stiffness_front_n_per_rad, 0.0);
  DOUBLES_EQUAL(42000.0, p.tire.cornering_stiffness_rear_n_per_rad, 0.0);
  DOUBLES_EQUAL(0.9, p.tire.mu_default, 1e-7);
  DOUBLES_EQUAL(20.0, p.tire.longitudinal_stiffness, 0.0);
}

TEST(params, optional_defaults_follow_the_spec) {
  constexpr betamu::Params p = betamu::default_params();
  CHECK_FALSE(p.inputs.ground_speed);
  CHECK_TRUE(p.inputs.wheel_speeds);
  CHECK_TRUE(p.inputs.motor_currents);
  DOUBLES_EQUAL(3.0, p.observer.min_speed_mps, 0.0);
  DOUBLES_EQUAL(30.0, p.observer.mu_hold_s, 0.0);
  UNSIGNED_LONGS_EQUAL(10u, p.observer.period_ms);
  UNSIGNED_LONGS_EQUAL(10000u, betamu::period_us(p));
  CHECK(p.observer.pole1_per_s < 0.0f);
  CHECK(p.observer.pole2_per_s < 0.0f);
}
