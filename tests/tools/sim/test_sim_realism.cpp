// Tests of the simulator's "car that lies" features against analytic results
// (docs/simulator.md, "Road slope", "Body roll", "Sensor errors", "Utilisation"):
// bank and grade in the dynamics, the loads and the accelerometer; roll tilt of
// the IMU; sensor scale errors and latency; the relative truth overrides
// against the bicycle model's yaw gain; the utilisation u(t); the tire peaks;
// the excitation search that makes a run reach a utilisation.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "betamu/params.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/sim/can_output.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/simulator.hpp"
#include "betamu/sim/tire.hpp"
#include "scenario_builders.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::sim;
using betamu::sim::test::constant;
using betamu::sim::test::ramp;
using betamu::sim::test::step;

namespace {
/// The builders' quiet cruise without sender jitter.
Scenario cruise(double speed_mps, double duration_s) {
  return betamu::sim::test::cruise(speed_mps, duration_s, 0.0);
}
}  // namespace

namespace {

constexpr double kDeg = 0.017453292519943295;




SimResult sim_run(const Scenario& sc, std::uint32_t truth_every = 1) {
  SimResult r;
  std::string error;
  SimOptions opt;
  opt.truth_every = truth_every;
  if (!simulate(sc, betamu::default_params(), opt, r, error)) FAIL(error.c_str());
  return r;
}

const TruthRow& row_at(const std::vector<TruthRow>& rows, double t) {
  const auto us = static_cast<std::uint64_t>(std::llround(t * 1e6));
  for (const auto& r : rows) {
    if (r.t_us >= us) return r;
  }
  return rows.back();
}

double sum_fz(const TruthRow& r) { return r.fz[0] + r.fz[1] + r.fz[2] + r.fz[3]; }

/// The IMU frames' decoded lateral accelerations (through the CAN codec) after t0.
std::vector<std::pair<double, double>> decoded_lat_accel(const SimResult& r, double t0) {
  std::vector<std::pair<double, double>> out;
  for (const auto& m : r.messages) {
    const double t = static_cast<double>(m.time_us) * 1e-6;
    if (m.frame != SensorFrame::Imu || t < t0) continue;
    betamu::protocol::ImuSignals s;
    CHECK(betamu::protocol::unpack_imu(to_can_frame(m), s));
    out.emplace_back(t, static_cast<double>(s.lat_accel_mps2));
  }
  return out;
}

}  // namespace

TEST_GROUP(sim_realism){};

// On a road banked by theta (left side lower) in a steady left corner, the body's
// kinematic a_y = v r is made by the tires AND gravity: sum F_y = m (v r - g sin theta);
// the accelerometer reads the specific force, a_y - g sin theta; the normal loads sum
// to m g cos theta and the lateral transfer follows the tires' force, not v r.
TEST(sim_realism, bank_changes_the_tire_force_the_loads_and_the_measured_lat_accel) {
  const double theta = 5.0 * kDeg;
  const TruthVehicle v = truth_from_params(betamu::default_params());
  Scenario flat = cruise(20.0, 8.0);
  flat.steering_road_wheel = true;
  flat.steering_rad.segments.push_back(step(0.03, 0.5, 1.0));
  Scenario bank = flat;
  bank.road.bank_rad = theta;
  const SimResult rf = sim_run(flat);
  const SimResult rb = sim_run(bank);
  const TruthRow& b = row_at(rb.truth, 7.5);
  const TruthRow& f = row_at(rf.truth, 7.5);
  const double g_y = kGravity * std::sin(theta);
  // Steady state: a_y = v r.
  DOUBLES_EQUAL(b.vx * b.yaw_rate, b.lat_accel, 0.01);
  // Tires: sum F_Y / m = a_y - g sin theta (wheel-frame forces rotated by delta).
  const double delta = b.road_wheel_angle;
  const double sum_fy = (b.fy_f * std::cos(delta) + b.fx_f * std::sin(delta)) + b.fy_r;
  DOUBLES_EQUAL(b.lat_accel - g_y, sum_fy / v.mass_kg, 0.01);
  // Loads: m g cos theta in total; front lateral transfer k_f m f_y h / t_f per wheel.
  DOUBLES_EQUAL(v.mass_kg * kGravity * std::cos(theta), sum_fz(b), 1e-6 * v.mass_kg * kGravity);
  const double k_f = v.chassis.roll_stiffness_front_share;
  DOUBLES_EQUAL(2.0 * k_f * v.mass_kg * (b.lat_accel - g_y) * v.cg_height_m / v.track_front_m,
                b.fz[FR] - b.fz[FL], 2.0);
  // The bank helps: less tire force than on the flat road at the same steering.
  CHECK(sum_fy < f.fy_f + f.fy_r);
  // The accelerometer, decoded from the CAN frames: a_y - g sin theta (within the
  // codec's 0.001 m/s^2 and the 10 ms between a frame and the truth row).
  for (const auto& [t, ay] : decoded_lat_accel(rb, 6.0)) {
    const TruthRow& row = row_at(rb.truth, t);
    DOUBLES_EQUAL(row.lat_accel - g_y, ay, 0.003);
  }
  // Not trivially so: on the flat road the same steering reads a_y itself, and the bank
  // shifts the reading by about g sin theta = 0.85 m/s^2.
  for (const auto& [t, ay] : decoded_lat_accel(rf, 6.0)) DOUBLES_EQUAL(row_at(rf.truth, t).lat_accel, ay, 0.003);
  CHECK(g_y > 0.8);
}

// Uphill at constant speed: gravity pulls back by g sin(gamma), which the drive
// supplies; the accelerometer reads +g sin(gamma) while the car does not accelerate;
// the loads sum to m g cos(gamma) and m g sin(gamma) h / (2 L) moves to each rear wheel.
TEST(sim_realism, grade_needs_traction_shifts_the_load_and_the_accelerometer_reads_it) {
  const double gamma = std::atan(0.05);
  const TruthVehicle v = truth_from_params(betamu::default_params());
  Scenario flat = cruise(20.0, 6.0);
  flat.chassis.rolling_resistance = 0.0;
  flat.chassis.drag_area_m2 = 0.0;
  Scenario up = flat;
  up.road.grade_rad = gamma;
  const SimResult r = sim_run(up);
  const SimResult rf = sim_run(flat);
  const TruthRow& row = row_at(r.truth, 5.0);
  const TruthRow& fl = row_at(rf.truth, 5.0);
  DOUBLES_EQUAL(0.0, row.long_accel, 0.01);   // the speed controller holds 20 m/s
  DOUBLES_EQUAL(20.0, row.vx, 0.02);
  const double gx = kGravity * std::sin(gamma);
  DOUBLES_EQUAL(v.mass_kg * gx, row.fx_f + row.fx_r, 0.01 * v.mass_kg * gx);
  DOUBLES_EQUAL(gx, row.imu_long_accel, 0.01);
  DOUBLES_EQUAL(v.mass_kg * kGravity * std::cos(gamma), sum_fz(row), 1e-6 * v.mass_kg * kGravity);
  const double shift = v.mass_kg * gx * v.cg_height_m / (2.0 * v.wheelbase_m());
  DOUBLES_EQUAL(shift, row.fz[RL] - fl.fz[RL] + (v.static_load_n(false) * (1.0 - std::cos(gamma))), 2.0);
  for (const auto& m : r.messages) {
    const double t = static_cast<double>(m.time_us) * 1e-6;
    if (m.frame == SensorFrame::Imu && t > 4.0) DOUBLES_EQUAL(gx, m.values[2], 0.012);
  }
  CHECK(gx > 0.45);  // the reading differs from the flat road's 0 by far more than the tolerance
}

// Roll tilt: phi = K_phi f_y / g; a body-fixed accelerometer reads
// f_y cos(phi) + g sin(phi) (flat road), more than a_y in a corner.
TEST(sim_realism, roll_tilt_adds_g_sin_phi_to_the_measured_lat_accel) {
  const double k_phi = 6.0;  // deg/g
  Scenario sc = cruise(20.0, 8.0);
  sc.steering_road_wheel = true;
  sc.steering_rad.segments.push_back(step(0.04, 0.5, 1.0));
  sc.chassis.roll_gradient_deg_per_g = k_phi;
  const SimResult r = sim_run(sc);
  const TruthRow& row = row_at(r.truth, 7.5);
  const double phi = k_phi * kDeg * row.lat_accel / kGravity;  // steady: f_y,f = a_y
  DOUBLES_EQUAL(phi, row.roll, 1e-4);
  CHECK(phi > 1.5 * kDeg);
  const auto decoded = decoded_lat_accel(r, 6.0);
  CHECK(decoded.size() > 150);
  for (const auto& [t, ay] : decoded) {
    const TruthRow& at = row_at(r.truth, t);
    const double p = k_phi * kDeg * at.lat_accel / kGravity;
    DOUBLES_EQUAL(at.lat_accel * std::cos(p) + kGravity * std::sin(p), ay, 0.004);
  }
  // g sin(phi) is about 0.27 m/s^2 here: far outside the tolerance above.
  CHECK(kGravity * std::sin(phi) - row.lat_accel * (1.0 - std::cos(phi)) > 0.25);
}

// A scale error multiplies the signal the sensor sends (noise off): every value of a
// scaled run is scale x the same message of the unscaled run (same seed, same schedule).
TEST(sim_realism, a_scale_error_scales_the_sent_signal) {
  Scenario sc = cruise(20.0, 5.0);
  sc.steering_rad.segments.push_back(step(0.6, 0.5, 1.0));
  Scenario scaled = sc;
  const struct { Signal s; double k; } errs[] = {{Signal::YawRate, 1.02}, {Signal::LatAccel, 0.97},
                                                 {Signal::LongAccel, 1.03}, {Signal::SteeringAngle, 1.05},
                                                 {Signal::WheelSpeedFL, 1.01}, {Signal::WheelSpeedRR, 0.99}};
  for (const auto& e : errs) scaled.sensors.channels[static_cast<std::size_t>(e.s)].scale = e.k;
  const SimResult a = sim_run(sc);
  const SimResult b = sim_run(scaled);
  LONGS_EQUAL(a.messages.size(), b.messages.size());
  int checked = 0;
  for (std::size_t i = 0; i < a.messages.size(); ++i) {
    const SensorMessage& ma = a.messages[i];
    const SensorMessage& mb = b.messages[i];
    LONGS_EQUAL(ma.time_us, mb.time_us);
    std::array<Signal, 3> sigs{};
    const std::size_t n = frame_signals(ma.frame, sigs);
    for (std::size_t k = 0; k < n; ++k) {
      double factor = 1.0;
      for (const auto& e : errs) {
        if (e.s == sigs[k]) factor = e.k;
      }
      DOUBLES_EQUAL(factor * ma.values[k], mb.values[k], 1e-12 * (1.0 + std::fabs(ma.values[k])));
      if (factor != 1.0 && std::fabs(ma.values[k]) > 0.1) ++checked;
    }
  }
  CHECK(checked > 1000);
}

// Latency: a frame sent at t carries the truth of t - latency; a steering step seen
// through a 20 ms sender crosses its half-height 20 ms later (within one 10 ms sample).
TEST(sim_realism, latency_delays_the_signal_content_and_keeps_the_schedule) {
  Scenario sc = cruise(15.0, 3.0);
  Segment s = step(0.5, 1.0, 0.05);  // 0.5 rad at the steering wheel, 50 ms ramp
  sc.steering_rad.segments.push_back(s);
  Scenario late = sc;
  late.sensors.latency_s[static_cast<std::size_t>(SensorFrame::Steering)] = 0.02;
  const SimResult a = sim_run(late);
  const SimResult b = sim_run(sc);
  LONGS_EQUAL(b.messages.size(), a.messages.size());
  double cross_a = -1.0, cross_b = -1.0;
  int n = 0;
  for (std::size_t i = 0; i < a.messages.size(); ++i) {
    const SensorMessage& m = a.messages[i];
    LONGS_EQUAL(b.messages[i].time_us, m.time_us);  // the schedule is unchanged
    if (m.frame != SensorFrame::Steering) continue;
    const double t = static_cast<double>(m.time_us) * 1e-6;
    // The content is the profile 20 ms earlier (interpolated between 1 ms steps: exact
    // on the linear ramp and the plateaus).
    DOUBLES_EQUAL(sc.steering_rad.value(std::max(t - 0.02, 0.0)), m.values[0], 2e-3);
    ++n;
    if (cross_a < 0.0 && m.values[0] >= 0.25) cross_a = t;
    if (cross_b < 0.0 && b.messages[i].values[0] >= 0.25) cross_b = t;
  }
  CHECK(n > 250);
  CHECK(cross_a > 0.0 && cross_b > 0.0);
  DOUBLES_EQUAL(0.02, cross_a - cross_b, 0.01 + 1e-9);
  // The other senders are not delayed: the IMU frames are identical.
  for (std::size_t i = 0; i < a.messages.size(); ++i) {
    if (a.messages[i].frame == SensorFrame::Imu) DOUBLES_EQUAL(b.messages[i].values[0], a.messages[i].values[0], 0.0);
  }
}

// The truth's utilisation: u_axle = sum |F_i| / sum mu(F_z,i) F_z,i (docs/simulator.md),
// u = the larger axle's. In a saturated steady corner (brush tire, far past the slip
// that saturates it) u = 1; in a linear one with q_mu = 0 it is a_y / (mu g) on each
// axle to first order (bicycle: F_y,axle = m a_y l_other / L, mu F_z,axle = mu m g l_other / L).
TEST(sim_realism, utilisation_is_one_when_saturated_and_a_y_over_mu_g_when_linear) {
  for (double mu : {0.5, 1.0}) {
    Scenario sat = cruise(15.0, 8.0);
    sat.road.mu = mu;
    sat.steering_road_wheel = true;
    sat.steering_rad.segments.push_back(step(0.5, 0.5, 1.0));  // 29 deg at the road wheel
    const SimResult r = sim_run(sat);
    const TruthRow& row = row_at(r.truth, 7.5);
    DOUBLES_EQUAL(1.0, row.u_f, 1e-6);  // the understeering car's front axle saturates
    DOUBLES_EQUAL(1.0, row.u, 1e-6);
    CHECK(row.u_r < 0.999);
    CHECK(row.peak_ratio[FL] > 1.0 && row.peak_ratio[FR] > 1.0);
  }
  Scenario lin = cruise(20.0, 8.0);
  lin.tire.mu_load_sensitivity = 0.0;
  lin.chassis.rolling_resistance = 0.0;
  lin.chassis.drag_area_m2 = 0.0;
  lin.steering_road_wheel = true;
  lin.steering_rad.segments.push_back(step(0.012, 0.5, 1.0));
  const SimResult r = sim_run(lin);
  const TruthRow& row = row_at(r.truth, 7.5);
  const double expect = row.lat_accel / kGravity;
  CHECK(expect > 0.1 && expect < 0.4);
  DOUBLES_EQUAL(expect, row.u_f, 0.01 * expect);
  DOUBLES_EQUAL(expect, row.u_r, 0.01 * expect);
  // And exactly its definition, recomputed from the per-wheel columns.
  TireCoefficients c;
  c.mu_load_sensitivity = 0.0;
  double f = 0.0, p = 0.0;
  for (std::size_t i : {FL, FR}) {
    f += std::hypot(row.fx[i], row.fy[i]);
    p += row.mu_wheel[i] * row.fz[i];
  }
  DOUBLES_EQUAL(f / p, row.u_f, 1e-9);
  for (std::size_t i = 0; i < kWheels; ++i) CHECK(row.peak_ratio[i] > 0.0 && row.peak_ratio[i] < 0.5);
}

// Truth overrides: the steady yaw gain follows the bicycle model of the truth vehicle,
// r / delta_sw = v / (i_s (L + K v^2)), K = (m / L)(l_r / C_f - l_f / C_r), each override
// moving it as the formula says (the vehicle file, and so the estimator, unchanged).
TEST(sim_realism, truth_overrides_change_the_yaw_gain_as_the_bicycle_model_says) {
  const betamu::Params p = betamu::default_params();
  const double speed = 25.0;
  struct Case { const char* what; double Scenario::*member; double k; };
  const Case cases[] = {{"none", &Scenario::mass_scale, 1.0},
                        {"mass +20 %", &Scenario::mass_scale, 1.2},
                        {"l_f +8 %", &Scenario::cg_to_front_axle_scale, 1.08},
                        {"steering ratio +10 %", &Scenario::steering_ratio_scale, 1.1},
                        {"yaw inertia +30 %", &Scenario::yaw_inertia_scale, 1.3}};
  double nominal_gain = 0.0;
  for (const Case& c : cases) {
    Scenario sc = cruise(speed, 8.0);
    sc.tire.stiffness_load_sensitivity = 0.0;  // C at the truth's own static load: C0
    sc.chassis.rolling_resistance = 0.0;
    sc.chassis.drag_area_m2 = 0.0;
    sc.*(c.member) = c.k;
    const double delta_sw = 0.004 * 15.0;  // rad at the steering wheel: a_y about 0.5 m/s^2, linear
    sc.steering_rad.segments.push_back(step(delta_sw, 0.5, 0.5));
    TruthVehicle v;
    std::string error;
    CHECK(make_truth(p, sc, v, error));
    DOUBLES_EQUAL(p.vehicle.cg_to_front_axle_m + p.vehicle.cg_to_rear_axle_m, v.wheelbase_m(), 1e-6);
    const SimResult r = sim_run(sc, 10);
    const TruthRow& row = row_at(r.truth, 7.5);
    const double l = v.wheelbase_m();
    const double cf = 2.0 * v.cornering_stiffness_front_n_per_rad;
    const double cr = 2.0 * v.cornering_stiffness_rear_n_per_rad;
    const double k_us = v.mass_kg / l * (v.lr_m / cf - v.lf_m / cr);
    const double gain = row.vx / (v.steering_ratio * (l + k_us * row.vx * row.vx));
    DOUBLES_EQUAL_TEXT(gain, row.yaw_rate / delta_sw, 0.02 * gain, c.what);
    if (c.k == 1.0) {
      nominal_gain = gain;
    } else if (c.member == &Scenario::yaw_inertia_scale) {
      DOUBLES_EQUAL(nominal_gain, gain, 1e-4 * nominal_gain);  // I_z: no steady-state effect
      DOUBLES_EQUAL(1.3 * p.vehicle.yaw_inertia_kgm2, v.yaw_inertia_kgm2, 1e-6);
    } else {
      CHECK_TEXT(std::fabs(gain / nominal_gain - 1.0) > 0.04, c.what);  // a change the 2 % cannot hide
    }
  }
}

// The tire peaks: the magic formula's shape is 1 at peak_slip and below on both sides,
// over the robustness matrix's range of C and E; the brush tire saturates at s = 3.
TEST(sim_realism, peak_slip_is_where_the_shape_peaks) {
  TireCoefficients c;
  c.model = TireModel::MagicFormula;
  for (double sc : {1.2, 1.3, 1.45, 1.65, 1.7}) {
    for (double e : {-1.5, -0.5, 0.0, 0.5}) {
      c.mf_shape_lateral = sc;
      c.mf_curvature_lateral = e;
      const double s = peak_slip(c, true);
      CHECK(std::isfinite(s) && s > 0.5);
      DOUBLES_EQUAL(1.0, shape(c, s, true), 1e-12);
      CHECK(shape(c, 0.9 * s, true) < 1.0 - 1e-5);
      CHECK(shape(c, 1.1 * s, true) < 1.0 - 1e-5);
    }
  }
  c.mf_shape_lateral = 1.0;
  CHECK(std::isinf(peak_slip(c, true)));  // C = 1: an asymptote, no finite peak
  c.model = TireModel::Brush;
  DOUBLES_EQUAL(3.0, peak_slip(c, true), 0.0);
}

// sustained_utilisation: the largest level held for the window, on a known profile
// (a triangle 0 -> 1 -> 0 over 2 s: held >= U for 2 (1 - U) s, so 0.9 for 0.2 s).
TEST(sim_realism, sustained_utilisation_is_the_level_held_for_the_window) {
  std::vector<TruthRow> rows;
  for (int i = 0; i <= 2000; ++i) {
    TruthRow r;
    r.t_us = static_cast<std::uint64_t>(i) * 1000u;
    const double t = i * 1e-3;
    r.u = t < 1.0 ? t : 2.0 - t;
    rows.push_back(r);
  }
  DOUBLES_EQUAL(0.9, sustained_utilisation(rows, 0.2), 1e-3);
  DOUBLES_EQUAL(0.5, sustained_utilisation(rows, 1.0), 1e-3);
  DOUBLES_EQUAL(0.0, sustained_utilisation(rows, 5.0), 0.0);
}

// The excitation search reaches the asked utilisation and leaves the scenario scaled.
TEST(sim_realism, reach_scales_the_excitation_to_the_asked_utilisation) {
  Scenario sc = cruise(16.7, 8.0);
  sc.steering_rad.segments.push_back(step(1.0, 1.0, 2.0));  // steering wheel, rad
  Scenario torque;
  torque.name = torque.path = "traction";
  torque.duration_s = 6.0;
  torque.initial_speed_mps = 10.0;
  torque.drive.mode = DriveMode::Torque;
  Segment tq = step(300.0, 2.0, 0.2);
  tq.end_s = 4.0;
  torque.drive.torque_all_nm.segments.push_back(tq);
  for (Scenario* s : {&sc, &torque}) {
    for (double target : {0.55, 0.75, 0.95}) {
      Scenario trial = *s;
      ReachResult rr;
      std::string error;
      SimOptions opt;
      CHECK_TEXT(reach_utilisation(trial, betamu::default_params(), opt, target, 0.02, 0.2, rr, error),
                 error.c_str());
      DOUBLES_EQUAL(target, rr.achieved, 0.02);
      SimResult r;
      CHECK(simulate(trial, betamu::default_params(), opt, r, error));
      DOUBLES_EQUAL(rr.achieved, sustained_utilisation(r.truth, 0.2), 1e-12);
      CHECK(rr.runs <= 20);
    }
  }
}

// axle_peak_ratio is the larger axle's mean of its wheels' peak ratios; the sustained
// peak ratio the largest level it holds for the window.
TEST(sim_realism, sustained_peak_ratio_is_the_axle_mean_held_for_the_window) {
  std::vector<TruthRow> rows;
  for (int i = 0; i <= 2000; ++i) {
    TruthRow r;
    r.t_us = static_cast<std::uint64_t>(i) * 1000u;
    const double t = i * 1e-3;
    const double tri = 2.0 * (t < 1.0 ? t : 2.0 - t);  // 0 -> 2 -> 0
    r.peak_ratio = {tri, 0.5 * tri, 3.0, 0.0};         // front mean 0.75 tri, rear 1.5
    rows.push_back(r);
  }
  DOUBLES_EQUAL(1.5, axle_peak_ratio(rows[0]), 1e-12);      // the rear
  DOUBLES_EQUAL(1.5, axle_peak_ratio(rows[1000]), 1e-12);   // front 0.75 x 2 = 1.5
  // With the rear at 1.5 throughout the larger axle's ratio never falls below 1.5; the
  // front alone (0.75 tri, up to 1.5) holds 0.9 x 1.5 = 1.35 for 0.2 s.
  DOUBLES_EQUAL(1.5, sustained_peak_ratio(rows, 0.2), 1e-3);
  for (auto& r : rows) r.peak_ratio[2] = 0.0;  // the front alone
  DOUBLES_EQUAL(1.35, sustained_peak_ratio(rows, 0.2), 1e-3);
}

// The excitation search can level the peak ratio: a traction phase past the slip peak.
TEST(sim_realism, reach_peak_scales_the_torque_past_the_slip_peak) {
  Scenario torque;
  torque.name = torque.path = "traction";
  torque.duration_s = 6.0;
  torque.initial_speed_mps = 10.0;
  torque.drive.mode = DriveMode::Torque;
  Segment tq = step(300.0, 2.0, 0.2);
  tq.end_s = 4.0;
  torque.drive.torque_all_nm.segments.push_back(tq);
  ReachResult rr;
  std::string error;
  SimOptions opt;
  CHECK_TEXT(reach_utilisation(torque, betamu::default_params(), opt, 1.3, 0.1, 0.2, rr, error,
                               ReachMeasure::PeakRatio),
             error.c_str());
  DOUBLES_EQUAL(1.3, rr.achieved, 0.1);
  SimResult r;
  CHECK(simulate(torque, betamu::default_params(), opt, r, error));
  DOUBLES_EQUAL(rr.achieved, sustained_peak_ratio(r.truth, 0.2), 1e-12);
}

// The new scenario keys load, and out-of-range values are refused naming the key.
TEST(sim_realism, the_new_keys_load_and_bad_values_are_refused) {
  const std::string dir = std::string(BETAMU_BINARY_DIR) + "/test_sim_realism";
  std::system(("mkdir -p " + dir).c_str());
  const std::string good = dir + "/good.toml";
  std::ofstream(good) << "[road]\nbank = -3\ngrade = 5\n[chassis]\nroll_gradient = 5.5\n"
                         "[truth.vehicle]\nmass_scale = 1.1\ncg_to_front_axle_scale = 0.95\n"
                         "yaw_inertia_scale = 0.8\nsteering_ratio_scale = 1.05\n"
                         "[sensors.yaw_rate]\nscale = 1.02\n[sensors.wheel_speed]\nscale = 0.99\n"
                         "[sensors.latency]\nimu = 0.02\nsteering = 0.01\n";
  Scenario sc;
  std::string error;
  CHECK_TEXT(load_scenario(good, sc, error), error.c_str());
  DOUBLES_EQUAL(-3.0 * kDeg, sc.road.bank_rad, 1e-12);
  DOUBLES_EQUAL(std::atan(0.05), sc.road.grade_rad, 1e-12);
  DOUBLES_EQUAL(5.5, sc.chassis.roll_gradient_deg_per_g, 0.0);
  DOUBLES_EQUAL(1.1, sc.mass_scale, 0.0);
  DOUBLES_EQUAL(0.95, sc.cg_to_front_axle_scale, 0.0);
  DOUBLES_EQUAL(0.8, sc.yaw_inertia_scale, 0.0);
  DOUBLES_EQUAL(1.05, sc.steering_ratio_scale, 0.0);
  DOUBLES_EQUAL(1.02, sc.sensors.channels[static_cast<std::size_t>(Signal::YawRate)].scale, 0.0);
  DOUBLES_EQUAL(0.99, sc.sensors.channels[static_cast<std::size_t>(Signal::WheelSpeedRL)].scale, 0.0);
  DOUBLES_EQUAL(0.02, sc.sensors.latency_s[static_cast<std::size_t>(SensorFrame::Imu)], 0.0);
  DOUBLES_EQUAL(0.01, sc.sensors.latency_s[static_cast<std::size_t>(SensorFrame::Steering)], 0.0);
  DOUBLES_EQUAL(0.0, sc.sensors.latency_s[static_cast<std::size_t>(SensorFrame::WheelSpeedFront)], 0.0);
  struct Case { const char* text; const char* expect; };
  const Case cases[] = {
      {"[road]\nbank = 45\n", "road.bank: out of range"},
      {"[road]\ngrade = -40\n", "road.grade: out of range"},
      {"[chassis]\nroll_gradient = 30\n", "chassis.roll_gradient: out of range"},
      {"[truth.vehicle]\nmass_scale = 0\n", "truth.vehicle.mass_scale: out of range"},
      {"[sensors.lat_accel]\nscale = 3\n", "sensors.lat_accel.scale: out of range"},
      {"[sensors.latency]\nimu = 0.5\n", "sensors.latency.imu: out of range"},
      {"[sensors.latency]\nradar = 0.01\n", "sensors.latency.radar: unknown key"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = dir + "/bad" + std::to_string(i++) + ".toml";
    std::ofstream(path) << c.text;
    CHECK_FALSE_TEXT(load_scenario(path, sc, error), c.text);
    CHECK_TEXT(error.find(c.expect) != std::string::npos, (error + " | wanted: " + c.expect).c_str());
  }
  // l_f scaled so far that the CG leaves the wheelbase: refused by make_truth.
  Scenario far = cruise(10.0, 1.0);
  far.cg_to_front_axle_scale = 2.5;
  TruthVehicle v;
  CHECK_FALSE(make_truth(betamu::default_params(), far, v, error));
  CHECK(error.find("cg_to_front_axle_scale") != std::string::npos);
}
