// Tests of the loads stage (firmware/core/src/loads.cpp) against analytic
// answers: the static loads from m, l_f, l_r; the quasi-static transfer
// m a_x h / L and m_axle a_y h / t, checked by the force and moment balances
// of the rigid body; the bounds (+-3 g, 2 % of the static load, a non-finite
// acceleration read as 0); the load-dependent cornering stiffness.
#include <cmath>

#include "betamu/core/loads.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu;
using namespace betamu::core;

namespace {
constexpr double kG = 9.80665;  // standard gravity, m/s^2 (independent of the code's constant)

// A vehicle whose numbers differ from the default vehicle's, so that no
// default can stand in for a parameter the code should read.
Params vehicle() {
  Params p = default_params();
  p.vehicle.mass_kg = 1500.0f;
  p.vehicle.cg_to_front_axle_m = 1.10f;
  p.vehicle.cg_to_rear_axle_m = 1.40f;
  p.vehicle.cg_height_m = 0.50f;
  p.vehicle.track_front_m = 1.50f;
  p.vehicle.track_rear_m = 1.48f;
  return p;
}
}  // namespace

TEST_GROUP(loads) {};

// F_z per front tire m g l_r / (2 L), per rear tire m g l_f / (2 L):
// 1500 kg, l_f 1.10 m, l_r 1.40 m: 4118.79 N and 3236.46 N.
TEST(loads, static_loads_from_mass_and_axle_distances) {
  const Params p = vehicle();
  const double L = 2.5;
  const double front = 1500.0 * kG * 1.40 / (2.0 * L);
  const double rear = 1500.0 * kG * 1.10 / (2.0 * L);
  DOUBLES_EQUAL(4118.793, front, 1e-3);  // the analytic answer itself
  DOUBLES_EQUAL(front, static_load_front_n(p), 1e-3 * front);
  DOUBLES_EQUAL(rear, static_load_rear_n(p), 1e-3 * rear);
  float fz[4];
  wheel_loads(p, 0.0f, 0.0f, fz);
  DOUBLES_EQUAL(front, fz[0], 1e-3 * front);
  DOUBLES_EQUAL(front, fz[1], 1e-3 * front);
  DOUBLES_EQUAL(rear, fz[2], 1e-3 * rear);
  DOUBLES_EQUAL(rear, fz[3], 1e-3 * rear);
}

// a_x = 2 m/s^2 (accelerating): m a_x h / L = 600 N leaves the front axle for
// the rear, 300 N per tire; the total stays m g and the pitch balance
// l_r F_z,rear - l_f F_z,front = m a_x h holds.
TEST(loads, longitudinal_transfer_balances_the_pitch_moment) {
  const Params p = vehicle();
  float fz[4];
  wheel_loads(p, 2.0f, 0.0f, fz);
  const double front0 = 1500.0 * kG * 1.40 / 5.0, rear0 = 1500.0 * kG * 1.10 / 5.0;
  DOUBLES_EQUAL(front0 - 300.0, fz[0], 0.5);
  DOUBLES_EQUAL(front0 - 300.0, fz[1], 0.5);
  DOUBLES_EQUAL(rear0 + 300.0, fz[2], 0.5);
  DOUBLES_EQUAL(rear0 + 300.0, fz[3], 0.5);
  const double total = double(fz[0]) + fz[1] + fz[2] + fz[3];
  DOUBLES_EQUAL(1500.0 * kG, total, 0.5);
  const double pitch = 1.40 * (double(fz[2]) + fz[3]) - 1.10 * (double(fz[0]) + fz[1]);
  DOUBLES_EQUAL(1500.0 * 2.0 * 0.50, pitch, 1.0);
}

// a_y = 4 m/s^2 (left turn, ISO 8855): the right wheels gain. Front axle
// m l_r / L a_y h / t_f = 840 kg x 4 x 0.5 / 1.5 = 1120 N, rear
// 660 kg x 4 x 0.5 / 1.48 = 891.9 N; the roll balance
// sum (F_z,right - F_z,left) t / 2 = m a_y h holds.
TEST(loads, lateral_transfer_onto_the_outer_wheels_balances_the_roll_moment) {
  const Params p = vehicle();
  float fz[4];
  wheel_loads(p, 0.0f, 4.0f, fz);
  const double front0 = 1500.0 * kG * 1.40 / 5.0, rear0 = 1500.0 * kG * 1.10 / 5.0;
  const double dyf = 1500.0 * 1.40 / 2.5 * 4.0 * 0.5 / 1.50;
  const double dyr = 1500.0 * 1.10 / 2.5 * 4.0 * 0.5 / 1.48;
  DOUBLES_EQUAL(1120.0, dyf, 1e-9);
  DOUBLES_EQUAL(front0 - dyf, fz[0], 0.5);  // FL
  DOUBLES_EQUAL(front0 + dyf, fz[1], 0.5);  // FR
  DOUBLES_EQUAL(rear0 - dyr, fz[2], 0.5);   // RL
  DOUBLES_EQUAL(rear0 + dyr, fz[3], 0.5);   // RR
  const double roll = (double(fz[1]) - fz[0]) * 0.75 + (double(fz[3]) - fz[2]) * 0.74;
  DOUBLES_EQUAL(1500.0 * 4.0 * 0.50, roll, 1.0);
}

// Beyond 3 g an acceleration is read as 3 g; a non-finite one as 0; a lifted
// wheel keeps 2 % of its static load.
TEST(loads, bounds_clamp_nan_and_lifted_wheel) {
  const Params p = vehicle();
  float at_limit[4], beyond[4], nan_in[4], level[4];
  wheel_loads(p, static_cast<float>(3.0 * kG), 0.0f, at_limit);
  wheel_loads(p, 100.0f, 0.0f, beyond);
  wheel_loads(p, std::nanf(""), INFINITY, nan_in);
  wheel_loads(p, 0.0f, 0.0f, level);
  for (int i = 0; i < 4; ++i) {
    DOUBLES_EQUAL(at_limit[i], beyond[i], 1e-3);
    DOUBLES_EQUAL(level[i], nan_in[i], 0.0);
  }
  // 3 g lateral: front transfer 840 x 29.4 x 0.5 / 1.5 = 8236 N > 4119 N static:
  // the inner wheels are lifted and keep 2 % of their static load.
  float lift[4];
  wheel_loads(p, 0.0f, 50.0f, lift);
  DOUBLES_EQUAL(0.02 * static_load_front_n(p), lift[0], 1e-3);
  DOUBLES_EQUAL(0.02 * static_load_rear_n(p), lift[2], 1e-3);
  CHECK(lift[1] > 2.0 * static_load_front_n(p));
}

// C_i(F_z) = C (F_z / F_z,static)^e: linear for e = 1, constant for e = 0,
// the ratio bounded to [0.02, 3].
TEST(loads, cornering_stiffness_follows_the_load) {
  Params p = vehicle();
  const double c_front = p.tire.cornering_stiffness_front_n_per_rad;
  const double c_rear = p.tire.cornering_stiffness_rear_n_per_rad;
  const float f0 = static_load_front_n(p);
  const float r0 = static_load_rear_n(p);
  p.observer.cornering_load_exponent = 1.0f;
  DOUBLES_EQUAL(1.2 * c_front, tire_stiffness_at_load(p, 0, 1.2f * f0), 1e-3 * c_front);
  DOUBLES_EQUAL(0.5 * c_rear, tire_stiffness_at_load(p, 3, 0.5f * r0), 1e-3 * c_rear);
  DOUBLES_EQUAL(3.0 * c_front, tire_stiffness_at_load(p, 1, 10.0f * f0), 1e-3 * c_front);
  DOUBLES_EQUAL(c_front, tire_stiffness_at_load(p, 0, std::nanf("")), 1e-3 * c_front);
  p.observer.cornering_load_exponent = 0.5f;
  DOUBLES_EQUAL(std::sqrt(2.0) * c_rear, tire_stiffness_at_load(p, 2, 2.0f * r0), 1e-3 * c_rear);
  p.observer.cornering_load_exponent = 0.0f;
  DOUBLES_EQUAL(c_front, tire_stiffness_at_load(p, 0, 2.0f * f0), 0.0);
}
