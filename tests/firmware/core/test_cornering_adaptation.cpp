// Tests of the cornering-stiffness adaptation (firmware/core,
// cornering_adaptation.hpp) against the independent test vehicle
// (test_vehicle.hpp: double precision, arctan tires, exact slip angles).
#include <cmath>
#include <cstdio>
#include <initializer_list>

#include "betamu/core/cornering_adaptation.hpp"
#include "betamu/core/estimator.hpp"
#include "betamu/core/loads.hpp"
#include "betamu/core/tire.hpp"
#include "betamu/params.hpp"
#include "test_vehicle.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu;
using namespace betamu::core;
using testveh::kDeg;

namespace {
struct Run {
  double scale = 0.0;
  double beta_err_deg = 0.0;  ///< |beta error| at the end
  double beta_rms_deg = 0.0;  ///< RMS beta error over the run
  double beta_rms_late_deg = 0.0;  ///< RMS beta error over the second half of the corners
};

/// Sensor offsets added to what the estimator sees (the vehicle is exact).
struct Offsets {
  double delta_rad = 0.0;  ///< road-wheel angle offset, rad
  double ay_mps2 = 0.0;    ///< lateral acceleration offset, m/s^2
  double ay_scale = 0.0;   ///< a_y read (1 + ay_scale) times too large (a roll-tilted sensor), 1
};

/// Steady corners at each a_y of `ays` (m/s^2) in turn, T seconds each, at
/// 20 m/s, mu 0.9, on a vehicle whose tires are `truth_scale` times stiffer
/// than the vehicle file says; the steering moves to the next corner's angle
/// over 1 s.
Run corners(double truth_scale, std::initializer_list<double> ays, bool adapt, double T = 12.0,
            bool mu_lateral = true, Offsets off = {}) {
  Params p = testveh::params();
  p.observer.cornering_adaptation = adapt;
  p.observer.mu_lateral = mu_lateral;
  p.tire.mu_default = 0.9f / kArctanPeakRatio;  // model mu 0.9, the truth's
  testveh::Vehicle car(p, 0.9);
  car.cf *= truth_scale;
  car.cr *= truth_scale;
  car.vx = 20.0;
  car.delta = testveh::steady_corner_delta(p, 0.9, 20.0, *ays.begin(), truth_scale);
  car.settle(6.0);
  Estimator est;
  est.init(p);
  std::uint64_t t = 0;
  Run r;
  double sq = 0.0, sq_late = 0.0;
  int n = 0, n_late = 0, corner_no = 0;
  const int n_corners = int(ays.size());
  for (double ay : ays) {
    const bool late = 2 * corner_no++ >= n_corners;
    const double d0 = car.delta;
    const double d1 = testveh::steady_corner_delta(p, 0.9, 20.0, ay, truth_scale);
    const int periods = int(T / 0.01 + 0.5);
    EstimatorOutputs out;
    for (int k = 0; k < periods; ++k) {
      car.delta = d0 + (d1 - d0) * std::fmin(k * 0.01, 1.0);
      for (int j = 0; j < 10; ++j) car.step(0.001);
      t += 10000;
      EstimatorInputs in = car.sample(t);
      in.road_wheel_angle_rad += static_cast<float>(off.delta_rad);
      in.lat_accel_mps2 = static_cast<float>(car.ay * (1.0 + off.ay_scale) + off.ay_mps2);
      est.step(in, out);
      r.scale = out.cornering_scale;
      r.beta_err_deg = std::fabs(double(out.beta_rad) - car.beta()) * kDeg;
      sq += r.beta_err_deg * r.beta_err_deg;
      ++n;
      if (late) {
        sq_late += r.beta_err_deg * r.beta_err_deg;
        ++n_late;
      }
    }
  }
  r.beta_rms_deg = std::sqrt(sq / n);
  r.beta_rms_late_deg = n_late > 0 ? std::sqrt(sq_late / n_late) : 0.0;
  return r;
}

Run corner(double truth_scale, double ay, bool adapt, double T = 12.0, bool mu_lateral = true) {
  return corners(truth_scale, {ay}, adapt, T, mu_lateral);
}
}  // namespace

TEST_GROUP(cornering_adaptation){};

// Corners at two levels of a_y (0.2 and 0.4 g, the lower and the upper half
// of the window): the scale converges to the truth's ratio (the test
// vehicle's tires are of the model's family), and beta with it.
TEST(cornering_adaptation, identifies_the_stiffness_scale_and_removes_the_beta_error) {
  for (double f : {0.7, 1.0, 1.3}) {
    const Run on = corners(f, {2.0, 3.6}, true);
    const Run off = corners(f, {2.0, 3.6}, false);
    std::printf("\n  truth C x%.1f: scale %.4f, beta error %.4f deg (without adaptation %.4f deg)", f,
                on.scale, on.beta_err_deg, off.beta_err_deg);
    DOUBLES_EQUAL(f, on.scale, 0.005 * f);
    CHECK(on.beta_err_deg < 0.01);
    if (f != 1.0) CHECK(off.beta_err_deg > 0.1);  // the case is one the adaptation has to fix
  }
  // It does not depend on the lateral mu information being on.
  DOUBLES_EQUAL(1.3, corners(1.3, {2.0, 3.6}, true, 12.0, false).scale, 0.005 * 1.3);
}

namespace {
/// Feeds the adaptation quasi-steady corners whose a_y sweeps 1.5..4 m/s^2 and
/// back (both directions), at 20 m/s with the default vehicle's static loads
/// and no drive force, and the yaw rate that gives the slip-angle difference
/// dalpha(X) for the model's X at the configured C; returns the scale.
template <class D>
float sweep(D dalpha_of_x, CorneringAdaptation& ca) {
  Params p = default_params();
  p.tire.mu_default = 0.9f;
  ca.init(p, 0.01f);
  const float fz[4] = {0.5f * static_load_front_n(p), 0.5f * static_load_front_n(p), 0.5f * static_load_rear_n(p),
                       0.5f * static_load_rear_n(p)};
  const float m = p.vehicle.mass_kg, lf = p.vehicle.cg_to_front_axle_m, lr = p.vehicle.cg_to_rear_axle_m;
  float cf = 0.0f, cr = 0.0f;
  for (int i = 0; i < 4; ++i) (i < 2 ? cf : cr) += tire_stiffness_at_load(p, i, fz[i]);
  for (int k = 0; k < 4000; ++k) {  // 40 s: two periods of 20 s
    const float ph = 2.0f * 3.14159265f * float(k) / 2000.0f;
    const float ay = (2.75f + 1.25f * std::sin(ph)) * (k < 2000 ? 1.0f : -1.0f);
    const float x = tire_slip_for_force(m * ay * lr / (lf + lr), cf, 0.9f, fz[0] + fz[1], 1.0f) -
                    tire_slip_for_force(m * ay * lf / (lf + lr), cr, 0.9f, fz[2] + fz[3], 1.0f);
    LateralMuInput in;
    in.valid = true;
    in.speed_mps = 20.0f;
    in.lat_accel_mps2 = ay;
    in.delta_rad = 0.0f;
    in.yaw_rate_radps = 20.0f * dalpha_of_x(x) / (lf + lr);  // dalpha = L r / v - delta
    for (int i = 0; i < 4; ++i) in.fz_n[i] = fz[i];
    ca.step(in, 0.9f);
  }
  return ca.scale();
}
}  // namespace

// The rule that refuses: data the model explains with one scale are fitted
// (the scale acts), data whose slip difference grows other than as the
// model's (here: none up to 2.5 m/s^2, then growing, as a car whose axles take
// up their first force without slip) leave a residual as large as the signal,
// and the scale does not act however the fit comes out.
TEST(cornering_adaptation, acts_only_when_one_scale_explains_the_data) {
  CorneringAdaptation ca;
  const float s_true = 1.25f;
  DOUBLES_EQUAL(s_true, sweep([&](float x) { return x / s_true; }, ca), 0.01);
  DOUBLES_EQUAL(1.0, ca.consistency(), 0.0);
  std::printf("\n  one scale: relative error %.4f", double(ca.relative_error()));
  // A slip difference that starts at |X| = 6 mrad (about 2.5 m/s^2 here).
  const float x0 = 0.006f;
  const float s = sweep([&](float x) { return x > 0 ? std::fmax(x - x0, 0.0f) * 1.6f : std::fmin(x + x0, 0.0f) * 1.6f; }, ca);
  std::printf("; dead band: fit %.3f, relative error %.4f, bands %.3f, scale %.3f", double(ca.fit()), double(ca.relative_error()), double(ca.band_disagreement()),
              double(s));
  CHECK(ca.band_disagreement() > 0.18f);  // beyond the 20 % (ln 1.2) at which it stops acting
  DOUBLES_EQUAL(1.0, s, 0.0);
}

// Offsets do not drive it once the corners have gone both ways (as on any
// road or circuit; here 0.2 and 0.37 g, left and right, 5 s each, within the
// fit's 10 s memory): with the vehicle file's stiffness right, a road-wheel
// angle offset of 0.1 deg (1.5 deg at the steering wheel) or an accelerometer
// offset of 0.1 m/s^2 shifts X / dalpha one way in left and the other way in
// right corners, and the bands disagree; the scale ends at 1 (within 1 %),
// and over the second half of the corners beta with the adaptation is no
// worse than without (the offsets' own beta error stays). Before that, from
// corners of one direction, an offset and a scale cannot be told apart: the
// first corners' s is biased (a regression bound on the whole run's RMS). A
// roll-tilted accelerometer (a_y read 2 % large: 1.2 deg of roll per g)
// scales the measured forces; the scale follows by the same 2 % and the slip
// angles F / (s C) stay right.
TEST(cornering_adaptation, offsets_and_roll_tilt_do_not_drive_it) {
  const Offsets cases[] = {{0.1 / kDeg, 0.0, 0.0}, {-0.1 / kDeg, 0.0, 0.0}, {0.0, 0.1, 0.0},
                           {0.0, -0.1, 0.0}, {0.0, 0.0, 0.02}};
  for (const Offsets& o : cases) {
    const Run on = corners(1.0, {2.0, -2.0, 3.6, -3.6, 2.0, -2.0, 3.6, -3.6}, true, 5.0, true, o);
    const Run off = corners(1.0, {2.0, -2.0, 3.6, -3.6, 2.0, -2.0, 3.6, -3.6}, false, 5.0, true, o);
    std::printf("\n  offsets delta %.2f deg, a_y %.2f m/s^2, a_y scale %.2f: scale %.4f, beta RMS second half %.4f deg "
                "(without adaptation %.4f), whole run %.4f (%.4f)",
                o.delta_rad * kDeg, o.ay_mps2, o.ay_scale, on.scale, on.beta_rms_late_deg, off.beta_rms_late_deg,
                on.beta_rms_deg, off.beta_rms_deg);
    DOUBLES_EQUAL(1.0 + o.ay_scale, on.scale, 0.01);
    CHECK(on.beta_rms_late_deg <= off.beta_rms_late_deg * 1.02 + 0.002);
    // The first corners, of one direction, are not protected (printed: the
    // whole run's RMS, 0.10-0.11 deg against 0.05 for the steering offset).
    CHECK(on.beta_rms_deg <= 0.13);  // a regression bound on that
  }
}

// No information, no change: driving straight, or cornering beyond the
// linear-range window (0.8 mu g), or the linear baseline model.
TEST(cornering_adaptation, holds_the_configured_stiffness_without_information) {
  DOUBLES_EQUAL(1.0, corner(1.3, 0.0, true, 5.0).scale, 0.0);
  DOUBLES_EQUAL(1.0, corner(1.3, 0.8 * 0.9 * 9.80665, true, 5.0).scale, 0.0);
  CorneringAdaptation ca;
  Params p = testveh::params();
  p.observer.model = ObserverModel::Linear;
  ca.init(p, 0.01f);
  LateralMuInput in;
  in.valid = true;
  in.speed_mps = 20.0f;
  in.yaw_rate_radps = 0.15f;
  in.lat_accel_mps2 = 3.0f;
  in.delta_rad = 0.0f;
  for (int i = 0; i < 4; ++i) in.fz_n[i] = 3400.0f;
  for (int k = 0; k < 1000; ++k) CHECK_FALSE(ca.step(in, 0.9f));
  DOUBLES_EQUAL(1.0, ca.scale(), 0.0);
  p.observer.model = ObserverModel::Nonlinear;
  ca.init(p, 0.01f);
  for (int k = 0; k < 1000; ++k) CHECK_TRUE(ca.step(in, 0.9f));  // the same data inform the nonlinear model
  CHECK(ca.information() > 0.0f);
}

// A front/rear stiffness ratio error of the vehicle file (+-15 %) in a steady
// corner: both axle forces follow l_r / l_f, so the slip difference is one
// equation for the two axles' stiffnesses, and the one scale fitted to it
// (the truth's tires of the model's family, C right on average) moves by
// (rho / k - k) / (rho - 1), k = sqrt(ratio), rho = alpha_f / alpha_r of the
// model: a 15 % ratio error becomes a 35-45 % scale error and a rear-slip
// (beta) error of about 2 rho / (rho - 1) times ln k (docs/observer.md, "The
// matrix runs above 0.5 deg"). A regression marker of a known limitation: a
// fix that identifies the ratio must change this expectation on purpose.
TEST(cornering_adaptation, a_front_rear_ratio_error_is_amplified_in_a_steady_corner) {
  for (double ratio : {1.15, 0.85}) {
    const double k = std::sqrt(ratio);
    Params p = testveh::params();
    p.tire.mu_default = 0.9f / kArctanPeakRatio;
    testveh::Vehicle car(p, 0.9);
    car.vx = 20.0;
    const float ay = 3.0f;
    car.delta = testveh::steady_corner_delta(p, 0.9, 20.0, ay);
    car.settle(6.0);
    // The model's slip ratio for the steady forces at the truth's C.
    const float m = p.vehicle.mass_kg, lf = p.vehicle.cg_to_front_axle_m, lr = p.vehicle.cg_to_rear_axle_m;
    const double af = tire_slip_for_force(p.tire.law, m * ay * lr / (lf + lr), 2.0f * p.tire.cornering_stiffness_front_n_per_rad,
                                          0.9f, static_load_front_n(p), 1.0f);
    const double ar = tire_slip_for_force(p.tire.law, m * ay * lf / (lf + lr), 2.0f * p.tire.cornering_stiffness_rear_n_per_rad,
                                          0.9f, static_load_rear_n(p), 1.0f);
    const double rho = af / ar;
    const double predicted = (rho / k - k) / (rho - 1.0);
    p.tire.cornering_stiffness_front_n_per_rad *= static_cast<float>(k);
    p.tire.cornering_stiffness_rear_n_per_rad /= static_cast<float>(k);
    CorneringAdaptation ca;
    ca.init(p, 0.01f);
    for (int n = 0; n < 1200; ++n) {  // 12 s
      for (int j = 0; j < 10; ++j) car.step(0.001);
      LateralMuInput in;
      in.valid = true;
      in.speed_mps = static_cast<float>(car.vx);
      in.lat_accel_mps2 = static_cast<float>(car.ay);
      in.yaw_rate_radps = static_cast<float>(car.r);
      in.yaw_accel_radps2 = static_cast<float>(car.rdot);
      in.delta_rad = static_cast<float>(car.delta);
      for (int i = 0; i < 4; ++i) in.fz_n[i] = static_cast<float>(car.fz[i]);
      ca.step(in, 0.9f);
    }
    std::printf("\n  ratio x%.2f in a steady corner: scale %.4f (predicted %.4f, rho %.3f), consistency %.3f", ratio,
                double(ca.scale()), predicted, rho, double(ca.consistency()));
    DOUBLES_EQUAL(1.0, ca.consistency(), 0.0);  // one operating point: nothing contradicts one scale
    DOUBLES_EQUAL(predicted, ca.scale(), 0.03 * predicted);
    CHECK(std::fabs(std::log(ca.scale())) > 2.0 * std::fabs(std::log(ratio)));  // the amplification itself
  }
}
