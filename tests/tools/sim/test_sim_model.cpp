// Tests of the truth vehicle model against analytic results: bicycle-model
// yaw-rate gain, axle saturation at mu F_z, mu steps, coasting, torque steps,
// tire calibration figures.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"
#include "betamu/sim/calibration.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/simulator.hpp"
#include "betamu/sim/tire.hpp"
#include "scenario_builders.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::sim;
using betamu::sim::test::constant;
using betamu::sim::test::ramp;
using betamu::sim::test::step;
using betamu::sim::test::cruise;

namespace {





SimResult sim_run(const Scenario& sc, std::uint32_t truth_every = 1) {
  SimResult r;
  std::string error;
  SimOptions opt;
  opt.truth_every = truth_every;
  const bool ok = simulate(sc, betamu::default_params(), opt, r, error);
  if (!ok) FAIL(error.c_str());
  return r;
}

double mean_over(const std::vector<TruthRow>& rows, double t0, double t1,
                 double TruthRow::*m) {
  double sum = 0.0;
  int n = 0;
  for (const auto& r : rows) {
    const double t = static_cast<double>(r.t_us) * 1e-6;
    if (t >= t0 && t <= t1) {
      sum += r.*m;
      ++n;
    }
  }
  return n ? sum / n : NAN;
}

const TruthRow& row_at(const std::vector<TruthRow>& rows, double t) {
  const auto us = static_cast<std::uint64_t>(std::llround(t * 1e6));
  for (const auto& r : rows) {
    if (r.t_us >= us) return r;
  }
  return rows.back();
}

}  // namespace

TEST_GROUP(sim_model){};

// Linear region: r / delta = v / (L + K v^2), K = (m/L)(l_r/C_f - l_f/C_r), axle stiffnesses.
// The bicycle model has no rolling resistance or drag; with them on, the outer
// wheels' larger rolling resistance adds an understeering yaw moment (about
// 1.5 % of the gain at 30 m/s), which is checked separately below.
TEST(sim_model, steady_state_yaw_rate_gain_matches_bicycle_model) {
  const TruthVehicle v = truth_from_params(betamu::default_params());
  const double cf = 2.0 * v.cornering_stiffness_front_n_per_rad;
  const double cr = 2.0 * v.cornering_stiffness_rear_n_per_rad;
  const double l = v.wheelbase_m();
  const double k_us = v.mass_kg / l * (v.lr_m / cf - v.lf_m / cr);
  CHECK(k_us > 0.0);  // the default vehicle understeers
  for (TireModel model : {TireModel::Brush, TireModel::MagicFormula}) {
    for (double speed : {10.0, 20.0, 30.0}) {
      // Road-wheel angle for a_y of about 0.5 m/s^2 (linear region).
      const double delta = 0.5 * (l + k_us * speed * speed) / (speed * speed);
      Scenario sc = cruise(speed, 8.0);
      sc.tire.model = model;
      sc.chassis.rolling_resistance = 0.0;
      sc.chassis.drag_area_m2 = 0.0;
      sc.steering_road_wheel = true;
      sc.steering_rad.segments.push_back(step(delta, 0.5, 0.5));
      const SimResult r = sim_run(sc, 10);
      const double yaw = mean_over(r.truth, 7.0, 8.0, &TruthRow::yaw_rate);
      const double vx = mean_over(r.truth, 7.0, 8.0, &TruthRow::vx);
      const double expected = vx * delta / (l + k_us * vx * vx);
      DOUBLES_EQUAL(expected, yaw, 0.02 * expected);
      // Not trivially true: the neutral-steer gain v / L is far off at speed.
      if (speed > 15.0) CHECK(std::fabs(vx * delta / l - yaw) > 0.1 * expected);
    }
  }
  // With rolling resistance and drag on: still within 4 %, and more understeer.
  Scenario sc = cruise(30.0, 8.0);
  const double delta = 0.5 * (l + k_us * 900.0) / 900.0;
  sc.steering_road_wheel = true;
  sc.steering_rad.segments.push_back(step(delta, 0.5, 0.5));
  const SimResult r = sim_run(sc, 10);
  const double yaw = mean_over(r.truth, 7.0, 8.0, &TruthRow::yaw_rate);
  const double expected = 30.0 * delta / (l + k_us * 900.0);
  CHECK(yaw < expected);
  DOUBLES_EQUAL(expected, yaw, 0.04 * expected);
}

TEST(sim_model, tire_saturates_at_mu_fz_and_stays_in_the_friction_circle) {
  TireCoefficients c;
  TireCorner corner;
  corner.nominal_load_n = 3700.0;
  corner.cornering_stiffness_n_per_rad = 35000.0;
  for (TireModel m : {TireModel::Brush, TireModel::MagicFormula}) {
    c.model = m;
    // Pure lateral at nominal load: peak equals mu F_z.
    double peak = 0.0;
    for (int i = 1; i < 600; ++i) {
      peak = std::max(peak, tire_forces(c, corner, 3700.0, 0.8, 0.0, std::tan(i * 0.001)).fy_n);
    }
    DOUBLES_EQUAL(0.8 * 3700.0, peak, 1e-3 * 0.8 * 3700.0);
    // Linear region: F_y = C tan(alpha).
    DOUBLES_EQUAL(35000.0 * 1e-4, tire_forces(c, corner, 3700.0, 0.8, 0.0, 1e-4).fy_n, 0.01);
    // Combined slip never leaves the friction circle.
    for (double kappa : {-0.3, -0.05, 0.02, 0.1, 0.5}) {
      for (double ta : {-0.3, -0.02, 0.0, 0.05, 0.4}) {
        const TireForces f = tire_forces(c, corner, 4200.0, 1.0, kappa, ta);
        CHECK(std::hypot(f.fx_n, f.fy_n) <= f.peak_force_n * (1.0 + 1e-9));
      }
    }
  }
  // Load sensitivity: more load, less friction coefficient, degressive stiffness.
  c.model = TireModel::Brush;
  CHECK(peak_mu(c, corner, 5000.0, 1.0) < 1.0);
  CHECK(peak_mu(c, corner, 2000.0, 1.0) > 1.0);
  CHECK(cornering_stiffness(c, corner, 7400.0) < 2.0 * 35000.0);
}

// An axle's lateral force saturates at about mu F_z; a mu step shows in the forces.
TEST(sim_model, axle_force_saturates_at_mu_fz_and_follows_a_mu_step) {
  for (double mu : {1.0, 0.5}) {
    // Constant speed, steering ramp far into saturation (the car understeers: front saturates).
    Scenario sc = cruise(15.0, 12.0);
    sc.road.mu = mu;
    sc.steering_rad.segments.push_back(ramp(4.0, 1.0, 11.0));  // rad at the steering wheel
    const SimResult r = sim_run(sc, 5);
    double peak = 0.0;
    double fz_at_peak = 0.0;
    for (const auto& row : r.truth) {
      if (std::fabs(row.fy_f) > peak) {
        peak = std::fabs(row.fy_f);
        fz_at_peak = row.fz[FL] + row.fz[FR];
      }
    }
    const double ratio = peak / (mu * fz_at_peak);
    CHECK(ratio > 0.90);
    CHECK(ratio < 1.0);
  }
  // mu step 1.0 -> 0.5 in a saturated steady corner: the front force halves.
  Scenario sc = cruise(15.0, 10.0);
  sc.steering_rad.segments.push_back(step(3.0, 0.5, 1.0));
  sc.road.steps.push_back({6.0, 0.5});
  const SimResult r = sim_run(sc, 5);
  const double before = std::fabs(mean_over(r.truth, 5.0, 5.9, &TruthRow::fy_f));
  const double after = std::fabs(mean_over(r.truth, 8.0, 10.0, &TruthRow::fy_f));
  const double fz_after = row_at(r.truth, 9.0).fz[FL] + row_at(r.truth, 9.0).fz[FR];
  CHECK(after < 0.6 * before);
  CHECK(after > 0.9 * 0.5 * fz_after);
  DOUBLES_EQUAL(0.5, row_at(r.truth, 7.0).mu, 1e-12);
  DOUBLES_EQUAL(1.0, row_at(r.truth, 5.0).mu, 1e-12);
}

// Coasting: m_eff dv/dt = -f_r m g - c v^2 has v(t) = sqrt(a/b) tan(atan(v0 sqrt(b/a)) - sqrt(ab) t).
TEST(sim_model, coasting_loses_speed_as_rolling_resistance_and_drag_say) {
  for (double drag_area : {0.0, 0.6}) {
    Scenario sc;
    sc.path = "coast.toml";
    sc.duration_s = 20.0;
    sc.initial_speed_mps = 25.0;
    sc.chassis.drag_area_m2 = drag_area;
    sc.sensors = SensorConfig{};
    const SimResult r = sim_run(sc, 10);
    const TruthVehicle& v = r.vehicle;
    const double a = v.chassis.rolling_resistance * v.mass_kg * kGravity / v.effective_mass_kg();
    const double b = 0.5 * v.chassis.air_density_kgpm3 * drag_area / v.effective_mass_kg();
    const double t = 20.0;
    double expected = 25.0 - a * t;
    if (b > 0.0) {
      expected = std::sqrt(a / b) * std::tan(std::atan(25.0 * std::sqrt(b / a)) - std::sqrt(a * b) * t);
    }
    const double lost = 25.0 - r.truth.back().vx;
    const double expected_lost = 25.0 - expected;
    CHECK(expected_lost > 1.0);
    DOUBLES_EQUAL(expected_lost, lost, 0.01 * expected_lost);
  }
}

// A torque step accelerates as m a = F: (m + 4 J / r^2) dv/dt = 4 T / r - f_r m g - drag.
TEST(sim_model, torque_step_accelerates_as_m_a_equals_f) {
  Scenario sc;
  sc.path = "torque.toml";
  sc.duration_s = 4.0;
  sc.initial_speed_mps = 10.0;
  sc.drive.mode = DriveMode::Torque;
  sc.drive.torque_all_nm.segments.push_back(step(200.0, 1.0, 0.0));
  sc.sensors = SensorConfig{};
  const SimResult r = sim_run(sc);
  const TruthVehicle& v = r.vehicle;
  for (double t : {2.0, 3.0, 4.0}) {
    const TruthRow& row = row_at(r.truth, t);
    const double drag = 0.5 * v.chassis.air_density_kgpm3 * v.chassis.drag_area_m2 * row.vx * row.vx;
    const double force = 4.0 * 200.0 / v.wheel_radius_m -
                         v.chassis.rolling_resistance * v.mass_kg * kGravity - drag;
    const double vdot = force / v.effective_mass_kg();
    // The body's a_x excludes the wheels' rotational inertia: m a_x = sum F_x - drag.
    DOUBLES_EQUAL(vdot, row.long_accel, 0.01 * vdot);
    // The tires deliver it with a small positive slip ratio.
    CHECK(row.slip[FL] > 0.0 && row.slip[FL] < 0.05);
  }
  // Speed gained over 1 s agrees with the integral of the acceleration.
  const double gained = row_at(r.truth, 4.0).vx - row_at(r.truth, 3.0).vx;
  const double mid = row_at(r.truth, 3.5).long_accel;
  DOUBLES_EQUAL(mid, gained, 0.01 * mid);
}

TEST(sim_model, reverses_with_negative_torque_and_speed) {
  Scenario sc;
  sc.path = "reverse.toml";
  sc.duration_s = 12.0;
  sc.drive.mode = DriveMode::Speed;
  Segment table;
  table.type = SegmentType::Table;
  table.points = {{0.0, 0.0}, {3.0, 2.0}, {5.0, 2.0}, {7.0, 0.0}, {8.0, 0.0}, {10.0, -2.0}, {12.0, -2.0}};
  sc.drive.speed_mps.segments.push_back(table);
  sc.steering_rad.segments.push_back(constant(1.0, 9.0));
  sc.sensors = SensorConfig{};
  const SimResult r = sim_run(sc, 10);
  DOUBLES_EQUAL(2.0, row_at(r.truth, 5.0).vx, 0.1);
  DOUBLES_EQUAL(0.0, row_at(r.truth, 8.0).vx, 0.1);
  const TruthRow& end = r.truth.back();
  DOUBLES_EQUAL(-2.0, end.vx, 0.15);
  CHECK(end.omega[FL] < 0.0);
  CHECK(end.torque[RL] < 0.0 || end.torque[FL] < 0.0);
  // Reversing with the wheel turned left turns the car clockwise (ISO: yaw rate < 0).
  CHECK(end.yaw_rate < -0.05);
  for (const auto& row : r.truth) CHECK(std::isfinite(row.beta) && std::isfinite(row.slip[RR]));
}

// Calibration: an axle's F_y / (C alpha) at half its peak force.
TEST(sim_model, brush_axles_are_calibrated_to_about_0_8_and_magic_formula_is_more_linear) {
  TruthVehicle v = truth_from_params(betamu::default_params());
  for (bool front : {true, false}) {
    v.tire.model = TireModel::Brush;
    const AxleCalibration b = calibrate_axle(v, front);
    DOUBLES_EQUAL(0.80, b.half_peak_ratio, 0.015);
    v.tire.model = TireModel::MagicFormula;
    const AxleCalibration m = calibrate_axle(v, front);
    DOUBLES_EQUAL(0.89, m.half_peak_ratio, 0.015);
    CHECK(m.half_peak_ratio > b.half_peak_ratio + 0.05);
  }
}

// The dynamic simulation follows the static axle characteristic (an independent path):
// a slow steering ramp at constant speed traces the front axle's curve.
TEST(sim_model, slow_steering_ramp_traces_the_static_axle_curve) {
  Scenario sc = cruise(15.0, 20.0);
  sc.steering_rad.segments.push_back(ramp(2.0, 1.0, 20.0));
  const SimResult r = sim_run(sc, 10);
  const TruthVehicle& v = r.vehicle;
  int checked = 0;
  for (const auto& row : r.truth) {
    const double t = static_cast<double>(row.t_us) * 1e-6;
    if (t < 3.0 || std::fabs(row.alpha_f) < 0.01 || std::fabs(row.alpha_f) > 0.1) continue;
    const double expected = axle_steady_force(v, true, row.alpha_f, 1.0);
    DOUBLES_EQUAL(expected, row.fy_f, 0.03 * expected);
    ++checked;
  }
  CHECK(checked > 50);
}

// Road friction as a function of time or distance: steps, patches, blends.
TEST(sim_model, road_friction_follows_steps_and_patches_in_time_or_distance) {
  RoadConfig road;
  road.mu = 1.0;
  road.steps = {{20.0, 0.3}, {10.0, 0.5}};  // given out of order on purpose
  road.patches = {{{4.0, 6.0, 0.2}}};
  DOUBLES_EQUAL(1.0, road.mu_at(0.0), 1e-12);
  DOUBLES_EQUAL(0.2, road.mu_at(5.0), 1e-12);   // inside the patch
  DOUBLES_EQUAL(1.0, road.mu_at(6.0), 1e-12);   // [from, to): back after it
  DOUBLES_EQUAL(0.5, road.mu_at(10.0), 1e-12);  // the first step
  DOUBLES_EQUAL(0.5, road.mu_at(19.9), 1e-12);
  DOUBLES_EQUAL(0.3, road.mu_at(25.0), 1e-12);  // the second step
  road.transition = 2.0;  // linear blends over 2 units
  DOUBLES_EQUAL(0.75, road.mu_at(11.0), 1e-12);  // halfway from 1.0 to 0.5
  DOUBLES_EQUAL(0.8, road.mu_at(4.5), 1e-12);    // a quarter of the way to the patch's 0.2
  DOUBLES_EQUAL(0.6, road.mu_at(5.0), 1e-12);    // a 2-wide patch never reaches its value

  // In distance, each wheel meets the step at its own place: the front axle
  // (l_f ahead of the CG) first, the rear (l_r behind) later.
  Scenario sc = cruise(20.0, 4.0);
  sc.road.distance_basis = true;
  sc.road.steps = {{40.0, 0.5}};
  const SimResult r = sim_run(sc);
  double d_front = -1.0, d_rear = -1.0, d_cg = -1.0;
  for (const auto& row : r.truth) {
    if (d_front < 0.0 && row.mu_wheel[FL] < 0.75) d_front = row.distance;
    if (d_rear < 0.0 && row.mu_wheel[RR] < 0.75) d_rear = row.distance;
    if (d_cg < 0.0 && row.mu < 0.75) d_cg = row.distance;
  }
  const double step_m = 20.0 * 0.001;  // distance per truth row
  DOUBLES_EQUAL(40.0 - r.vehicle.lf_m, d_front, step_m);
  DOUBLES_EQUAL(40.0 + r.vehicle.lr_m, d_rear, step_m);
  DOUBLES_EQUAL(40.0, d_cg, step_m);
  // In time, every wheel at once.
  Scenario st = cruise(20.0, 3.0);
  st.road.steps = {{2.0, 0.5}};
  const SimResult rt = sim_run(st);
  DOUBLES_EQUAL(1.0, row_at(rt.truth, 1.999).mu_wheel[RL], 1e-12);
  DOUBLES_EQUAL(0.5, row_at(rt.truth, 2.0).mu_wheel[FL], 1e-12);
  DOUBLES_EQUAL(0.5, row_at(rt.truth, 2.0).mu_wheel[RR], 1e-12);
}

// A direct yaw moment from a left/right torque difference: the tires' longitudinal
// forces make the commanded moment, and the car turns left without steering.
TEST(sim_model, direct_yaw_moment_comes_from_the_torque_difference) {
  Scenario sc = cruise(16.7, 6.0);
  Segment n = step(1200.0, 1.0, 0.3);
  n.end_s = 4.0;
  sc.yaw_moment_nm.segments.push_back(n);
  const SimResult r = sim_run(sc);
  const TruthRow& mid = row_at(r.truth, 3.5);
  DOUBLES_EQUAL(1200.0, mid.n_yaw, 0.02 * 1200.0);
  CHECK(mid.torque[FR] > mid.torque[FL] && mid.torque[RR] > mid.torque[RL]);
  CHECK(mid.yaw_rate > 0.01);          // counter-clockwise (ISO 8855)
  CHECK(mid.road_wheel_angle == 0.0);  // no steering
  DOUBLES_EQUAL(0.0, row_at(r.truth, 5.5).n_yaw, 20.0);
  DOUBLES_EQUAL(0.0, row_at(r.truth, 0.9).yaw_rate, 1e-9);
}

// Sensors: truth + bias + white noise, then the sensor's own resolution; the
// steering rate is the angle's derivative; a_y is the accelerometer at the CG.
TEST(sim_model, sensors_add_bias_noise_and_resolution_to_the_truth) {
  Scenario sc = cruise(20.0, 6.0);
  sc.steering_rad.segments.push_back(ramp(0.5, 1.0, 2.0));  // 0.5 rad/s for 1 s at the wheel
  auto& yaw = sc.sensors.channels[static_cast<std::size_t>(Signal::YawRate)];
  yaw.noise_std = 0.002;
  yaw.bias = 0.003;
  sc.sensors.channels[static_cast<std::size_t>(Signal::LatAccel)].resolution = 0.05;
  const SimResult r = sim_run(sc);
  double sum = 0.0, sum_sq = 0.0;
  int n = 0, n_rate = 0, n_ay = 0;
  for (const auto& m : r.messages) {
    const TruthRow& row = row_at(r.truth, static_cast<double>(m.time_us) * 1e-6);
    const double t = static_cast<double>(m.time_us) * 1e-6;
    if (m.frame == SensorFrame::Imu) {
      const double e = m.values[0] - row.yaw_rate;  // within one 1 ms step of the truth row
      sum += e;
      sum_sq += e * e;
      ++n;
      // Resolution 0.05 m/s^2: a multiple of it, within half of it of the truth.
      const double q = m.values[1] / 0.05;
      DOUBLES_EQUAL(std::round(q), q, 1e-9);
      if (t > 3.0) {
        DOUBLES_EQUAL(row.lat_accel, m.values[1], 0.025 + 0.05);
        ++n_ay;
      }
    } else if (m.frame == SensorFrame::Steering && t > 1.2 && t < 1.8) {
      DOUBLES_EQUAL(0.5, m.values[1], 1e-6);  // rate, rad/s (noise off)
      ++n_rate;
    }
  }
  CHECK(n > 500 && n_rate > 50 && n_ay > 200);
  const double mean = sum / n;
  const double sd = std::sqrt(sum_sq / n - mean * mean);
  DOUBLES_EQUAL(0.003, mean, 4.0 * 0.002 / std::sqrt(static_cast<double>(n)) + 2e-5);
  DOUBLES_EQUAL(0.002, sd, 0.1 * 0.002);
}
