// Tests of tools/accuracy: the metrics against hand-computed answers.
#include <cmath>
#include <string>

#include "betamu/eval/metrics.hpp"

#include <CppUTest/TestHarness.h>

using betamu::eval::Metrics;
using betamu::eval::Table;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

Table make(const std::string& csv) {
  Table t;
  std::string error;
  CHECK_TEXT(betamu::eval::parse_csv(csv, "mem.csv", t, error), error.c_str());
  return t;
}

/// Truth: 1 s at 1 kHz, beta = 0, mu = 1, a_y = 2 m/s^2 for t < 0.5 (linear
/// region) then 6 m/s^2 (>= 0.4 g: nonlinear), vx = 20 m/s.
Table truth() {
  std::string csv = "t,beta,mu,lat_accel,vx\n";
  for (int i = 0; i <= 1000; ++i) {
    const double t = i * 0.001;
    csv += std::to_string(t) + ",0,1," + (t < 0.5 ? "2" : "6") + ",20\n";
  }
  return make(csv);
}
}  // namespace

TEST_GROUP(eval_metrics){};

TEST(eval_metrics, csv_parser_reports_file_and_line) {
  Table t;
  std::string error;
  CHECK_FALSE(betamu::eval::parse_csv("a,b\n1,2\n3\n", "x.csv", t, error));
  STRCMP_EQUAL("x.csv:3: expected 2 cells, got 1", error.c_str());
  CHECK_FALSE(betamu::eval::parse_csv("a,b\n1,zz\n", "x.csv", t, error));
  STRCMP_EQUAL("x.csv:2: not a number: 'zz'", error.c_str());
}

TEST(eval_metrics, empty_cell_is_no_value) {
  Table t;
  std::string error;
  CHECK_TRUE(betamu::eval::parse_csv("a,b\n1,\n", "x.csv", t, error));
  DOUBLES_EQUAL(1.0, t.rows.at(0).at(0), 0.0);
  CHECK_TRUE(std::isnan(t.rows.at(0).at(1)));
}

TEST(eval_metrics, interpolation_is_linear_and_clamped) {
  const Table t = make("t,v\n0,0\n1,10\n2,30\n");
  DOUBLES_EQUAL(5.0, betamu::eval::interpolate(t, 0, 1, 0.5), 1e-12);
  DOUBLES_EQUAL(20.0, betamu::eval::interpolate(t, 0, 1, 1.5), 1e-12);
  DOUBLES_EQUAL(0.0, betamu::eval::interpolate(t, 0, 1, -1.0), 1e-12);
  DOUBLES_EQUAL(30.0, betamu::eval::interpolate(t, 0, 1, 5.0), 1e-12);
}

TEST(eval_metrics, rms_and_max_split_by_region) {
  // Ticks every 10 ms; error 1 deg in the linear half, alternating 2 and 4 deg
  // in the nonlinear half: RMS there sqrt((4 + 16) / 2) = sqrt(10).
  std::string csv = "t,beta,mu,beta_valid,mu_identified,degraded,tire_saturation\n";
  for (int k = 0; k < 100; ++k) {
    const double t = k * 0.01;
    const double e_deg = t < 0.5 ? 1.0 : (k % 2 == 0 ? 2.0 : 4.0);
    csv += std::to_string(t) + "," + std::to_string(e_deg * kDeg) + ",1,1,0," +
           (k < 10 ? "1" : "0") + "," + (t < 0.5 ? "0" : "1") + "\n";
  }
  Metrics m;
  std::string error;
  CHECK_TEXT(betamu::eval::evaluate(make(csv), truth(), {}, m, error), error.c_str());
  UNSIGNED_LONGS_EQUAL(100, m.ticks);
  UNSIGNED_LONGS_EQUAL(50, m.beta_linear.n);
  UNSIGNED_LONGS_EQUAL(50, m.beta_nonlinear.n);
  DOUBLES_EQUAL(1.0, m.beta_linear.rms_deg, 1e-4);
  DOUBLES_EQUAL(std::sqrt(10.0), m.beta_nonlinear.rms_deg, 1e-4);
  DOUBLES_EQUAL(4.0, m.beta_nonlinear.max_deg, 1e-4);
  DOUBLES_EQUAL(std::sqrt((50 * 1.0 + 25 * 4.0 + 25 * 16.0) / 100.0), m.beta_all.rms_deg, 1e-4);
  DOUBLES_EQUAL(1.0, m.coverage, 1e-12);
  DOUBLES_EQUAL(0.1, m.share_degraded, 1e-12);
  DOUBLES_EQUAL(0.5, m.share_tire_saturation, 1e-12);
  DOUBLES_EQUAL(0.0, m.share_mu_identified, 1e-12);
}

TEST(eval_metrics, invalid_ticks_are_not_scored_but_lower_coverage) {
  std::string csv = "t,beta,mu,beta_valid,mu_identified,degraded,tire_saturation\n";
  for (int k = 0; k < 100; ++k) {
    // Invalid ticks carry a huge error that must not count.
    const bool valid = k >= 25;
    csv += std::to_string(k * 0.01) + "," + (valid ? "0" : "1") + ",1," + (valid ? "1" : "0") +
           ",0,0,0\n";
  }
  Metrics m;
  std::string error;
  CHECK_TEXT(betamu::eval::evaluate(make(csv), truth(), {}, m, error), error.c_str());
  UNSIGNED_LONGS_EQUAL(75, m.beta_all.n);
  DOUBLES_EQUAL(0.0, m.beta_all.max_deg, 1e-12);
  DOUBLES_EQUAL(0.75, m.coverage, 1e-12);
}

TEST(eval_metrics, mu_time_to_identify) {
  // mu estimate 0.5 until 0.3 s, then 0.95: within 0.1 of the truth (1.0) from 0.3 s on.
  std::string csv = "t,beta,mu,beta_valid,mu_identified,degraded,tire_saturation\n";
  for (int k = 0; k < 100; ++k) {
    const double t = k * 0.01;
    csv += std::to_string(t) + ",0," + (k < 30 ? "0.5" : "0.95") + ",1,1,0,0\n";
  }
  Metrics m;
  std::string error;
  CHECK_TEXT(betamu::eval::evaluate(make(csv), truth(), {}, m, error), error.c_str());
  DOUBLES_EQUAL(0.29, m.time_to_identify_s, 1e-9);
  DOUBLES_EQUAL(-0.05, m.mu_final_error, 1e-9);
  DOUBLES_EQUAL(std::sqrt((30 * 0.25 + 70 * 0.0025) / 100.0), m.mu_rms, 1e-9);
}

TEST(eval_metrics, missing_column_is_an_error) {
  Metrics m;
  std::string error;
  CHECK_FALSE(betamu::eval::evaluate(make("t,beta\n0,0\n"), truth(), {}, m, error));
  STRCMP_EQUAL("replay CSV has no column 'mu'", error.c_str());
}

namespace {
/// Replay rows for the kinematic integration: every 10 ms for 1 s at speed v,
/// yaw rate r, a_y, a_x = 0, and the flags the evaluation needs.
std::string kinematic_replay(double v, double r, double ay) {
  std::string csv =
      "t,beta,mu,v,beta_valid,mu_identified,degraded,tire_saturation,yaw_rate_meas,"
      "lat_accel_meas,long_accel_meas\n";
  for (int k = 0; k <= 100; ++k) {
    csv += std::to_string(k * 0.01) + ",0,1," + std::to_string(v) + ",1,0,0,0," +
           std::to_string(r) + "," + std::to_string(ay) + ",0\n";
  }
  return csv;
}
}  // namespace

TEST(eval_metrics, kinematic_beta_integrates_the_measured_signals) {
  betamu::eval::EvalOptions opt;
  std::string error;
  // Steady turn: a_y = v r, beta stays 0.
  Table steady = make(kinematic_replay(20.0, 0.1, 2.0));
  CHECK_TEXT(betamu::eval::add_kinematic_beta(steady, opt, error), error.c_str());
  const int cb = steady.column("beta_kinematic");
  CHECK(cb >= 0);
  DOUBLES_EQUAL(0.0, steady.rows.back()[static_cast<std::size_t>(cb)], 1e-12);
  // a_y / v - r = 3/20 - 0.1 = 0.05 rad/s: 0.05 rad after 1 s (cos beta ~ 0.9988).
  Table drift = make(kinematic_replay(20.0, 0.1, 3.0));
  CHECK(betamu::eval::add_kinematic_beta(drift, opt, error));
  const double b = drift.rows.back()[static_cast<std::size_t>(cb)];
  DOUBLES_EQUAL(0.05, b, 1e-4);
  CHECK(b < 0.05);  // the cos beta term
  // Its score: beta truth 0, so the error is the drift itself.
  Metrics m;
  opt.beta_column = "beta_kinematic";
  CHECK_TEXT(betamu::eval::evaluate(drift, truth(), opt, m, error), error.c_str());
  DOUBLES_EQUAL(b / kDeg, m.beta_all.max_deg, 1e-6);
  // Below the minimum speed the integration is held at 0.
  Table slow = make(kinematic_replay(2.0, 0.0, 1.0));
  CHECK(betamu::eval::add_kinematic_beta(slow, betamu::eval::EvalOptions{}, error));
  DOUBLES_EQUAL(0.0, slow.rows.back()[static_cast<std::size_t>(cb)], 0.0);
  // A missing input column is an error.
  Table bare = make("t,beta,mu\n0,0,1\n");
  CHECK_FALSE(betamu::eval::add_kinematic_beta(bare, betamu::eval::EvalOptions{}, error));
  STRCMP_EQUAL("replay CSV has no column 'v'", error.c_str());
}

TEST(eval_metrics, mu_identification_is_timed_from_the_start_of_traction) {
  // Truth: mu 0.5, a_x = 0 until 0.2 s, then 0.3 g = 0.6 mu g (>= 0.5: traction).
  std::string tcsv = "t,beta,mu,lat_accel,vx,long_accel\n";
  for (int i = 0; i <= 3000; ++i) {
    const double t = i * 0.001;
    tcsv += std::to_string(t) + ",0,0.5,0,20," + (t < 0.2 ? "0" : "2.94") + "\n";
  }
  // Estimate: 0.9 (the default) until 0.8 s, then 0.55.
  std::string csv = "t,beta,mu,beta_valid,mu_identified,degraded,tire_saturation\n";
  for (int k = 0; k < 300; ++k) {
    const double t = k * 0.01;
    csv += std::to_string(t) + ",0," + (t < 0.8 - 1e-9 ? "0.9" : "0.55") + ",1,1,0,0\n";
  }
  Metrics m;
  std::string error;
  CHECK_TEXT(betamu::eval::evaluate(make(csv), make(tcsv), {}, m, error), error.c_str());
  DOUBLES_EQUAL(0.20, m.excitation_start_s, 1e-9);
  DOUBLES_EQUAL(0.79 - 0.20, m.time_to_identify_after_excitation_s, 1e-9);
  DOUBLES_EQUAL(0.79, m.time_to_identify_s, 1e-9);
  DOUBLES_EQUAL(0.05, m.mu_abs_error_1p5s, 1e-9);
  // No long_accel in the truth (or no traction phase): -1.
  CHECK_TEXT(betamu::eval::evaluate(make(csv), truth(), {}, m, error), error.c_str());
  DOUBLES_EQUAL(-1.0, m.excitation_start_s, 0.0);
  DOUBLES_EQUAL(-1.0, m.time_to_identify_after_excitation_s, 0.0);
  DOUBLES_EQUAL(-1.0, m.mu_abs_error_1p5s, 0.0);
}

TEST(eval_metrics, aligned_series_puts_the_truth_beside_each_tick) {
  const Table replay = make("t,beta,mu\n10.005,0.1,0.9\n10.015,0.2,0.9\n");
  const Table tr = make("t,beta,mu,vx\n10.0,0,1,20\n10.01,0.01,1,21\n10.02,0.03,1,22\n");
  Table out;
  std::string error;
  CHECK_TEXT(betamu::eval::aligned_series(replay, tr, {"beta", "vx", "nope"}, {"beta"}, out, error),
             error.c_str());
  LONGS_EQUAL(4, out.columns.size());
  STRCMP_EQUAL("true_beta", out.columns[1].c_str());
  STRCMP_EQUAL("true_vx", out.columns[2].c_str());
  STRCMP_EQUAL("beta", out.columns[3].c_str());
  LONGS_EQUAL(2, out.rows.size());
  DOUBLES_EQUAL(0.0, out.rows[0][0], 1e-12);
  DOUBLES_EQUAL(0.01, out.rows[1][0], 1e-9);
  DOUBLES_EQUAL(0.005, out.rows[0][1], 1e-9);  // halfway between 0 and 0.01
  DOUBLES_EQUAL(21.5, out.rows[1][2], 1e-9);
  DOUBLES_EQUAL(0.2, out.rows[1][3], 1e-12);
  CHECK_FALSE(betamu::eval::aligned_series(replay, tr, {}, {"missing"}, out, error));
  STRCMP_EQUAL("replay CSV has no column 'missing'", error.c_str());
}

namespace {
/// 100 ticks of 10 ms. The nonlinear observer: beta exact, valid throughout.
/// The linear one: 5 deg off and NOT valid (beta_linear_valid 0) for the
/// first 30 ticks, then 1 deg off and valid: its own flag must gate it.
std::string two_observers_replay() {
  std::string csv =
      "t,beta,beta_linear,mu,beta_valid,beta_linear_valid,mu_identified,degraded,tire_saturation\n";
  for (int k = 0; k < 100; ++k) {
    const bool early = k < 30;
    csv += std::to_string(k * 0.01) + ",0," + std::to_string((early ? 5.0 : 1.0) * kDeg) + ",1,1," +
           (early ? "0" : "1") + ",0,0,0\n";
  }
  return csv;
}
}  // namespace

TEST(eval_metrics, valid_column_follows_the_estimate_column) {
  STRCMP_EQUAL("beta_valid", betamu::eval::valid_column_for("beta").c_str());
  STRCMP_EQUAL("beta_linear_valid", betamu::eval::valid_column_for("beta_linear").c_str());
  STRCMP_EQUAL("beta_kinematic_valid", betamu::eval::valid_column_for("beta_kinematic").c_str());
  STRCMP_EQUAL("beta_other_valid", betamu::eval::valid_column_for("beta_other").c_str());
}

TEST(eval_metrics, linear_column_is_scored_with_beta_linear_valid) {
  const Table replay = make(two_observers_replay());
  std::string error;
  betamu::eval::EvalOptions opt;
  Metrics nl, lin;
  CHECK_TEXT(betamu::eval::evaluate(replay, truth(), opt, nl, error), error.c_str());
  DOUBLES_EQUAL(1.0, nl.coverage, 1e-12);
  DOUBLES_EQUAL(1.0, nl.share_beta_valid, 1e-12);
  LONGS_EQUAL(100, nl.beta_all.n);
  opt.beta_column = "beta_linear";
  CHECK_TEXT(betamu::eval::evaluate(replay, truth(), opt, lin, error), error.c_str());
  // Scored with BetaValid of the nonlinear observer this was coverage 1.0 and
  // a 5 deg maximum over 100 ticks.
  DOUBLES_EQUAL(0.70, lin.coverage, 1e-12);
  DOUBLES_EQUAL(0.70, lin.share_beta_valid, 1e-12);
  LONGS_EQUAL(70, lin.beta_all.n);
  DOUBLES_EQUAL(1.0, lin.beta_all.max_deg, 1e-4);  // 6 digits in the CSV
  DOUBLES_EQUAL(1.0, lin.beta_all.rms_deg, 1e-4);
  // An explicit validity column overrides the rule.
  opt.valid_column = "beta_valid";
  CHECK_TEXT(betamu::eval::evaluate(replay, truth(), opt, lin, error), error.c_str());
  DOUBLES_EQUAL(1.0, lin.coverage, 1e-12);
  DOUBLES_EQUAL(5.0, lin.beta_all.max_deg, 1e-4);
  // No validity column for the estimate: an error naming it, never a fallback.
  opt.valid_column.clear();
  const Table old = make("t,beta,beta_linear,mu,beta_valid,mu_identified,degraded,tire_saturation\n0,0,0,1,1,0,0,0\n");
  CHECK_FALSE(betamu::eval::evaluate(old, truth(), opt, lin, error));
  STRCMP_EQUAL("replay CSV has no column 'beta_linear_valid'", error.c_str());
}

TEST(eval_metrics, empty_validity_cell_is_not_valid) {
  const Table replay =
      make("t,beta,mu,beta_valid,mu_identified,degraded,tire_saturation\n0,0,1,,0,0,0\n0.01,0,1,1,0,0,0\n");
  Metrics m;
  std::string error;
  CHECK_TEXT(betamu::eval::evaluate(replay, truth(), {}, m, error), error.c_str());
  DOUBLES_EQUAL(0.5, m.coverage, 1e-12);
  LONGS_EQUAL(1, m.beta_all.n);
}

TEST(eval_metrics, kinematic_column_is_valid_where_the_integration_runs) {
  // 100 ticks: 2 m/s (below the 3 m/s minimum: held at 0) for 20 ticks, then
  // 20 m/s, with the yaw rate missing at 10 ticks. The truth (20 m/s
  // throughout) counts every tick for coverage; the kinematic estimate is
  // valid at the 70 ticks where it integrated, whatever beta_valid says
  // (0 throughout here).
  std::string csv =
      "t,beta,mu,v,beta_valid,mu_identified,degraded,tire_saturation,yaw_rate_meas,"
      "lat_accel_meas,long_accel_meas\n";
  for (int k = 0; k < 100; ++k) {
    const bool slow = k < 20;
    const bool gap = k >= 50 && k < 60;
    csv += std::to_string(k * 0.01) + ",0,1," + (slow ? "2" : "20") + ",0,0,0,0," + (gap ? "" : "0.1") +
           ",2,0\n";
  }
  Table replay = make(csv);
  std::string error;
  betamu::eval::EvalOptions opt;
  CHECK_TEXT(betamu::eval::add_kinematic_beta(replay, opt, error), error.c_str());
  const int cv = replay.column("beta_kinematic_valid");
  CHECK(cv >= 0);
  DOUBLES_EQUAL(0.0, replay.rows[19][static_cast<std::size_t>(cv)], 0.0);
  DOUBLES_EQUAL(1.0, replay.rows[20][static_cast<std::size_t>(cv)], 0.0);
  DOUBLES_EQUAL(0.0, replay.rows[55][static_cast<std::size_t>(cv)], 0.0);
  opt.beta_column = "beta_kinematic";
  Metrics m;
  CHECK_TEXT(betamu::eval::evaluate(replay, truth(), opt, m, error), error.c_str());
  DOUBLES_EQUAL(0.70, m.coverage, 1e-12);
  DOUBLES_EQUAL(0.70, m.share_beta_valid, 1e-12);
  LONGS_EQUAL(70, m.beta_all.n);
  // A CSV that brings beta_kinematic must bring its validity too.
  Table half = make("t,v,yaw_rate_meas,lat_accel_meas,long_accel_meas,beta_kinematic\n0,20,0,0,0,0\n");
  CHECK_FALSE(betamu::eval::add_kinematic_beta(half, opt, error));
  STRCMP_EQUAL("replay CSV has a column 'beta_kinematic' but no 'beta_kinematic_valid'", error.c_str());
}

// The robustness-matrix metrics (docs/results.md, "Robustness matrix") on hand-made series.
TEST(eval_metrics, robustness_metrics_count_the_identified_ticks_and_time_from_the_evidence) {
  // Truth, 2 s at 1 ms: mu 1.0; u = 0.95 on [0.5, 0.8), else 0.3; the front-left wheel
  // past its peak (peak_ratio 1.2) on [0.3, 0.35): the evidence starts at 0.3 s.
  std::string tcsv = "t,beta,mu,lat_accel,vx,u,peak_ratio_fl\n";
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * 0.001;
    const bool high = t >= 0.5 - 1e-9 && t < 0.8 - 1e-9;
    const bool past = t >= 0.3 - 1e-9 && t < 0.35 - 1e-9;
    tcsv += std::to_string(t) + ",0,1,0,20," + (high ? "0.95" : "0.3") + "," + (past ? "1.2" : "0.1") + "\n";
  }
  // Replay, 200 ticks at 10 ms: MuIdentified from 0.6 s; RoadFriction 1.0, but 1.05 on
  // [0.6, 1.0) and 1.2 on [1.0, 1.1); MuUncertainty 0.05 throughout.
  // MuLowerBound 0.4, but 1.1 on [1.5, 1.6).
  std::string csv = "t,beta,mu,beta_valid,mu_identified,degraded,tire_saturation,mu_uncertainty,mu_lower_bound\n";
  for (int k = 0; k < 200; ++k) {
    const double t = k * 0.01;
    const char* mu = t >= 1.0 - 1e-9 && t < 1.1 - 1e-9 ? "1.2" : (t >= 0.6 - 1e-9 && t < 1.0 - 1e-9 ? "1.05" : "1.0");
    const char* lb = t >= 1.5 - 1e-9 && t < 1.6 - 1e-9 ? "1.1" : "0.4";
    csv += std::to_string(t) + ",0," + mu + ",1," + (t >= 0.6 - 1e-9 ? "1" : "0") + ",0,0,0.05," + lb + "\n";
  }
  Metrics m;
  std::string error;
  CHECK_TEXT(betamu::eval::evaluate(make(csv), make(tcsv), {}, m, error), error.c_str());
  DOUBLES_EQUAL(0.95, m.u_sustained, 1e-12);            // held 0.3 s >= 0.2 s
  DOUBLES_EQUAL(130.0 / 140.0, m.share_identified_within, 1e-12);
  DOUBLES_EQUAL(0.2, m.mu_overshoot_identified, 1e-9);
  DOUBLES_EQUAL(190.0 / 200.0, m.share_within_2_uncertainty, 1e-12);
  DOUBLES_EQUAL(0.3, m.evidence_start_s, 1e-9);          // the wheel, before u >= 0.9 at 0.5 s
  DOUBLES_EQUAL(0.3, m.time_to_identify_evidence_s, 1e-9);
  // MuLowerBound: 1.1 - 1.0 above the road (no drop of mu: the same without the 2 s after
  // one); against the peak u x mu of [t - 2, t - 0.1] (0.95 from t = 0.6 s): 0.4 / 0.95.
  DOUBLES_EQUAL(0.1, m.lower_bound_excess, 1e-9);
  DOUBLES_EQUAL(0.1, m.lower_bound_excess_steady, 1e-9);
  DOUBLES_EQUAL(0.4 / 0.95, m.lower_bound_peak_ratio, 1e-9);
  // A window longer than the high phase: the base level; without the optional columns: NaN.
  betamu::eval::EvalOptions opt;
  opt.utilisation_window_s = 0.5;
  CHECK(betamu::eval::evaluate(make(csv), make(tcsv), opt, m, error));
  DOUBLES_EQUAL(0.3, m.u_sustained, 1e-12);
  CHECK(betamu::eval::evaluate(make("t,beta,mu,beta_valid,mu_identified,degraded,tire_saturation\n0,0,1,1,0,0,0\n"),
                               truth(), {}, m, error));
  CHECK(std::isnan(m.u_sustained));
  CHECK(std::isnan(m.share_identified_within));   // nothing identified
  CHECK(std::isnan(m.share_within_2_uncertainty));  // no mu_uncertainty column
  CHECK(std::isnan(m.time_to_identify_evidence_s));
  CHECK(std::isnan(m.lower_bound_excess));  // no mu_lower_bound column
  CHECK(std::isnan(m.lower_bound_peak_ratio));
}

// Past a force peak: an axle's mean peak ratio >= 1 starts the peak metrics; one wheel
// past its peak alone does not; the ticks after the peak count until the hold ends.
TEST(eval_metrics, peak_metrics_time_from_an_axle_past_its_peak_until_the_hold_ends) {
  // Truth, 3 s at 1 ms, mu 1.0: the front wheels at peak ratio 1.2 on [0.5, 0.7) (the
  // front axle past its peak); the rear-left alone at 1.5 on [0.2, 0.3) (the rear axle's
  // mean 0.8: not past).
  std::string tcsv = "t,beta,mu,lat_accel,vx,u,peak_ratio_fl,peak_ratio_fr,peak_ratio_rl,peak_ratio_rr\n";
  for (int i = 0; i <= 3000; ++i) {
    const double t = i * 0.001;
    const bool front = t >= 0.5 - 1e-9 && t < 0.7 - 1e-9;
    const bool rear = t >= 0.2 - 1e-9 && t < 0.3 - 1e-9;
    const char* pf = front ? "1.2" : "0.1";
    tcsv += std::to_string(t) + ",0,1,0,20,0.5," + pf + "," + pf + "," + (rear ? "1.5" : "0.1") + ",0.1\n";
  }
  // Replay, 300 ticks at 10 ms: MuIdentified on [0.8, 2.0), MuUncertainty 0.05;
  // RoadFriction 1.0, but 1.2 on [1.0, 1.1).
  std::string csv = "t,beta,mu,beta_valid,mu_identified,degraded,tire_saturation,mu_uncertainty\n";
  for (int k = 0; k < 300; ++k) {
    const double t = k * 0.01;
    const bool mi = t >= 0.8 - 1e-9 && t < 2.0 - 1e-9;
    csv += std::to_string(t) + ",0," + (t >= 1.0 - 1e-9 && t < 1.1 - 1e-9 ? "1.2" : "1.0") + ",1," +
           (mi ? "1" : "0") + ",0,0,0.05\n";
  }
  betamu::eval::EvalOptions opt;
  opt.mu_hold_s = 1.0;  // the hold ends 1 s after the last tick past the peak (0.699 s)
  Metrics m;
  std::string error;
  CHECK_TEXT(betamu::eval::evaluate(make(csv), make(tcsv), opt, m, error), error.c_str());
  DOUBLES_EQUAL(0.5, m.peak_start_s, 1e-9);
  DOUBLES_EQUAL(0.3, m.time_to_identify_peak_s, 1e-9);
  // Ticks 0.50 .. 1.69 (120), identified from 0.80 (90).
  DOUBLES_EQUAL(90.0 / 120.0, m.share_identified_after_peak, 1e-12);
  // 120 identified ticks, 10 of them 0.2 off with 2 sigma 0.1.
  DOUBLES_EQUAL(110.0 / 120.0, m.share_within_2_uncertainty_identified, 1e-12);
  DOUBLES_EQUAL(290.0 / 300.0, m.share_within_2_uncertainty, 1e-12);
  // Without the peak-ratio columns: NaN; with them but never past: -1.
  CHECK(betamu::eval::evaluate(make(csv), truth(), opt, m, error));
  CHECK(std::isnan(m.peak_start_s));
  CHECK(std::isnan(m.time_to_identify_peak_s));
  std::string flat = "t,beta,mu,lat_accel,vx,peak_ratio_fl,peak_ratio_fr,peak_ratio_rl,peak_ratio_rr\n"
                     "0,0,1,0,20,0.9,0.9,0.9,0.9\n3,0,1,0,20,0.9,0.9,0.9,0.9\n";
  CHECK(betamu::eval::evaluate(make(csv), make(flat), opt, m, error));
  DOUBLES_EQUAL(-1.0, m.peak_start_s, 0.0);
  CHECK(std::isnan(m.share_identified_after_peak));
}

// A recorded drive: the window, the optional columns (n/a when absent), the
// high-g ticks and the scale's settling time, against hand-computed answers.
TEST(eval_metrics, recorded_drive_window_flags_and_scale) {
  // truth(): a_y 2 then 6 m/s^2; ask for "corners" at >= 0.5 g (the 6 m/s^2 half).
  std::string csv = "t,beta,beta_valid,mu,mu_identified,mu_lower_bound,cornering_scale\n";
  for (int i = 0; i < 10; ++i) {
    const double t = 0.1 * i;
    const double err = (i % 2 == 0 ? 1.0 : -1.0) * (t < 0.5 ? 1.0 : 2.0) * kDeg;  // 1 deg, then 2 deg
    const double scale = i < 7 ? 0.8 + 0.01 * i : 1.0;  // outside 2 % of 1.0 until tick 6
    csv += std::to_string(t) + "," + std::to_string(err) + "," + (i == 9 ? "0" : "1") + "," +
           std::to_string(1.0 + 0.1 * i) + "," + (i >= 5 ? "1" : "0") + "," + std::to_string(0.1 * i) + "," +
           std::to_string(scale) + "\n";
  }
  const Table replay = make(csv);
  betamu::eval::RecordedOptions opt;
  opt.high_g_g = 5.0 / 9.80665;
  opt.high_g_window_s = 0.0;  // the corners on the instantaneous a_y (the sustained one below)
  betamu::eval::RecordedMetrics m;
  std::string error;
  CHECK_TEXT(betamu::eval::evaluate_recorded(replay, truth(), opt, m, error), error.c_str());
  LONGS_EQUAL(10, m.ticks);
  LONGS_EQUAL(9, m.beta.n);  // the last tick has no BetaValid
  DOUBLES_EQUAL(std::sqrt((5 * 1.0 + 4 * 4.0) / 9.0), m.beta.rms_deg, 1e-4);  // std::to_string rounds to 1e-6 rad
  DOUBLES_EQUAL(2.0, m.beta.max_deg, 1e-4);
  DOUBLES_EQUAL(0.9, m.coverage, 1e-12);
  DOUBLES_EQUAL(1.0, m.mu_min, 1e-9);
  DOUBLES_EQUAL(1.9, m.mu_max, 1e-9);
  DOUBLES_EQUAL(0.1, m.mu_clamp_distance, 1e-9);  // 2.0 - 1.9
  LONGS_EQUAL(5, m.high_g_ticks);                  // t = 0.5 .. 0.9
  DOUBLES_EQUAL(0.5, m.lower_bound_min_high_g, 1e-9);
  DOUBLES_EQUAL(0.7, m.lower_bound_mean_high_g, 1e-9);
  DOUBLES_EQUAL(0.5, m.share_mu_identified, 1e-12);
  CHECK_TRUE(std::isnan(m.share_mu_from_lateral));  // no such column: n/a
  CHECK_TRUE(std::isnan(m.share_mu_held));
  DOUBLES_EQUAL(0.8, m.scale_min, 1e-9);
  DOUBLES_EQUAL(1.0, m.scale_max, 1e-9);
  DOUBLES_EQUAL(1.0, m.scale_final, 1e-9);
  DOUBLES_EQUAL(0.6, m.scale_settle_s, 1e-9);  // the last tick outside the band is t = 0.6
  // Sustained over the default 0.5 s: the mean of a_y over [t - 0.5, t] is
  // (6 (t - 0.5) + 2 (1 - t)) / 0.5 = 8 t - 2, >= 4.9 m/s^2 from t = 0.8625 s: the tick 0.9 alone.
  betamu::eval::RecordedOptions sus;
  sus.high_g_g = 5.0 / 9.80665;
  CHECK_TEXT(betamu::eval::evaluate_recorded(replay, truth(), sus, m, error), error.c_str());
  LONGS_EQUAL(1, m.high_g_ticks);
  DOUBLES_EQUAL(0.9, m.lower_bound_min_high_g, 1e-9);
  // The second half alone.
  opt.from_s = 0.45;
  CHECK_TEXT(betamu::eval::evaluate_recorded(replay, truth(), opt, m, error), error.c_str());
  LONGS_EQUAL(5, m.ticks);
  DOUBLES_EQUAL(2.0, m.beta.rms_deg, 1e-4);  // std::to_string rounds to 1e-6 rad
  DOUBLES_EQUAL(0.1, m.scale_settle_s, 1e-9);  // from t = 0.5 to 0.6
  // An empty window is an error.
  opt.from_s = 5.0;
  CHECK_FALSE(betamu::eval::evaluate_recorded(replay, truth(), opt, m, error));
  STRCMP_EQUAL("no replay tick in the window", error.c_str());
}
