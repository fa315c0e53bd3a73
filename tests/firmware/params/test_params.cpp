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

TEST(params, every_key_has_one_tier) {
  // Every key of the schema (and vehicle.name) has a tier, and the tier list
  // names no key the schema lacks (its rows = the schema's keys + 1).
  int keys = 1;
  betamu::KeyTier t{};
  CHECK_TRUE(betamu::key_tier("vehicle", "name", t));
  CHECK(t == betamu::KeyTier::Vehicle);
#define TIER_F(s, k, m, req, def, lo, lox, hi, hix, unit, doc) \
  ++keys;                                                       \
  CHECK_TEXT(betamu::key_tier(#s, #k, t), #s "." #k);            \
  if (req) CHECK_TEXT(t == betamu::KeyTier::Vehicle, #s "." #k " is required: a vehicle key");
#define TIER_U(s, k, m, req, def, lo, hi, unit, doc) \
  ++keys;                                             \
  CHECK_TEXT(betamu::key_tier(#s, #k, t), #s "." #k);
#define TIER_B(s, k, m, req, def, doc) \
  ++keys;                               \
  CHECK_TEXT(betamu::key_tier(#s, #k, t), #s "." #k);
#define TIER_E(s, k, m, def, names, doc) \
  ++keys;                                 \
  CHECK_TEXT(betamu::key_tier(#s, #k, t), #s "." #k);
#define TIER_A(s, k, m, fallback, doc) \
  ++keys;                               \
  CHECK_TEXT(betamu::key_tier(#s, #k, t), #s "." #k);
  BETAMU_FLOAT_PARAMS(TIER_F)
  BETAMU_UINT_PARAMS(TIER_U)
  BETAMU_BOOL_PARAMS(TIER_B)
  BETAMU_ENUM_PARAMS(TIER_E)
  BETAMU_AXLE_PARAMS(TIER_A)
#undef TIER_A
#undef TIER_F
#undef TIER_U
#undef TIER_B
#undef TIER_E
  int rows = 0;
#define TIER_ROW(s, k, tier) ++rows;
  BETAMU_KEY_TIERS(TIER_ROW)
#undef TIER_ROW
  CHECK_EQUAL(keys, rows);
  CHECK_FALSE(betamu::key_tier("observer", "no_such_key", t));
  // A deprecated name is no key of its own (the loader reads it as its new one).
  CHECK_FALSE(betamu::key_tier("observer", "rolling_resistance", t));
  // A tuning key and an expert one.
  CHECK_TRUE(betamu::key_tier("observer", "min_speed", t));
  CHECK(t == betamu::KeyTier::Tuning);
  CHECK_TRUE(betamu::key_tier("observer", "gain_coupling_min", t));
  CHECK(t == betamu::KeyTier::Expert);
}
