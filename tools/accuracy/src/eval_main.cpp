// betamu-eval --truth TRUTH.csv --replay REPLAY.csv [--beta-column NAME[,NAME...]]
//             [--valid-column NAME[,NAME...]] [--label L[,L...]] [--header] [--series OUT.csv]
//
// Prints one CSV row of accuracy metrics (see metrics.hpp) per estimate
// column; --header prints the header row first. Labels: one per column, or a
// single label (then "L:column" when there are several columns). The column
// beta_kinematic scores the pure kinematic integration of the replay's
// measured signals (computed here when the replay CSV has no such column).
// Each column is scored (errors, coverage, share_beta_valid) on the ticks its
// own validity column marks: beta_valid for beta, beta_linear_valid for
// beta_linear, beta_kinematic_valid (speed >= --min-speed, inputs measured)
// for beta_kinematic, X_valid for X; --valid-column names others, one per column.
// --series writes the replay's ticks with the truth beside them (for plots).
//
// betamu-eval --recorded --truth TRUTH.csv --replay REPLAY.csv [--from T] [--to T]
//             [--label L] [--header]
//
// A recorded drive (real data, no truth mu): one CSV row of RecordedMetrics
// (metrics.hpp) over the replay ticks with T_from <= t < T_to (the CSVs' own
// clock, s): beta over BetaValid, coverage, RoadFriction range and distance to
// its clamps, MuLowerBound where |a_y| >= 1 g, the shares of MuIdentified,
// MuFromLateral and MuHeld, the cornering_scale summary; "n/a" for a column
// the replay CSV does not have.
// Exit 2 with "FILE:LINE: reason" on bad input.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "betamu/version/version.hpp"
#include "betamu/eval/metrics.hpp"

int main(int argc, char** argv) {
  CLI::App app{"betamu-eval: beta and mu accuracy of a betamu-replay CSV against betamu-sim truth"};
  std::string truth_path, replay_path, series_path;
  std::vector<std::string> columns{"beta"}, labels{"run"}, valid_columns;
  betamu::eval::EvalOptions opt;
  bool header = false, recorded = false;
  betamu::eval::RecordedOptions ropt;
  app.add_option("--truth", truth_path, "truth CSV written by betamu-sim")->required();
  app.add_option("--replay", replay_path, "CSV written by betamu-replay --csv")->required();
  app.add_option("--beta-column", columns, "estimate column(s): beta, beta_linear, beta_kinematic, ...")
      ->delimiter(',');
  app.add_option("--valid-column", valid_columns,
                 "validity column(s), one per --beta-column (default: beta_valid for beta, X_valid for X)")
      ->delimiter(',');
  app.add_option("--min-speed", opt.min_speed_mps, "coverage counts ticks above this speed, m/s");
  app.add_option("--excitation-share", opt.excitation_share,
                 "a traction phase starts where the truth a_x >= this share of mu g");
  app.add_option("--label", labels, "first cell of each row")->delimiter(',');
  app.add_flag("--header", header, "print the header row first");
  app.add_flag("--recorded", recorded, "score a recorded drive (truth without mu): one row of RecordedMetrics");
  app.add_option("--from", ropt.from_s, "--recorded: first tick time of the window, s (the CSVs' clock)");
  app.add_option("--to", ropt.to_s, "--recorded: end of the window (exclusive), s");
  app.add_option("--series", series_path, "write the ticks with the truth beside them to this CSV");
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "betamu-eval")) return *rc;
  if (labels.size() != 1 && labels.size() != columns.size()) {
    std::cerr << "--label: give one label, or one per --beta-column\n";
    return 2;
  }
  if (!valid_columns.empty() && valid_columns.size() != columns.size()) {
    std::cerr << "--valid-column: give one per --beta-column\n";
    return 2;
  }
  betamu::eval::Table truth, replay;
  std::string error;
  if (!betamu::eval::read_csv(truth_path, truth, error) ||
      !betamu::eval::read_csv(replay_path, replay, error)) {
    std::cerr << error << "\n";
    return 2;
  }
  if (recorded) {
    ropt.min_speed_mps = opt.min_speed_mps;
    betamu::eval::RecordedMetrics m;
    if (!betamu::eval::evaluate_recorded(replay, truth, ropt, m, error)) {
      std::cerr << replay_path << ": " << error << "\n";
      return 2;
    }
    if (header) {
      std::printf(
          "label,ticks,beta_rms_deg,beta_max_deg,beta_n,coverage,mu_min,mu_max,mu_clamp_distance,"
          "high_g_ticks,lower_bound_min_high_g,lower_bound_mean_high_g,share_mu_identified,"
          "share_mu_from_lateral,share_mu_held,scale_min,scale_max,scale_final,scale_settle_s\n");
    }
    const auto f = [](double x) {
      char b[32];
      if (std::isfinite(x)) {
        std::snprintf(b, sizeof b, "%.4f", x);
      } else {
        std::snprintf(b, sizeof b, "n/a");
      }
      return std::string(b);
    };
    std::printf("%s,%zu,%s,%s,%zu,%s,%s,%s,%s,%zu,%s,%s,%s,%s,%s,%s,%s,%s,%s\n", labels[0].c_str(), m.ticks,
                f(m.beta.rms_deg).c_str(), f(m.beta.max_deg).c_str(), m.beta.n, f(m.coverage).c_str(),
                f(m.mu_min).c_str(), f(m.mu_max).c_str(), f(m.mu_clamp_distance).c_str(), m.high_g_ticks,
                f(m.lower_bound_min_high_g).c_str(), f(m.lower_bound_mean_high_g).c_str(),
                f(m.share_mu_identified).c_str(), f(m.share_mu_from_lateral).c_str(), f(m.share_mu_held).c_str(),
                f(m.scale_min).c_str(), f(m.scale_max).c_str(), f(m.scale_final).c_str(),
                f(m.scale_settle_s).c_str());
    return 0;
  }
  for (const auto& c : columns) {
    if (c == "beta_kinematic" && !betamu::eval::add_kinematic_beta(replay, opt, error)) {
      std::cerr << replay_path << ": " << error << "\n";
      return 2;
    }
  }
  if (header) {
    std::printf(
        "label,column,ticks,beta_rms_deg,beta_max_deg,lin_rms_deg,lin_max_deg,lin_n,nonlin_rms_deg,"
        "nonlin_max_deg,nonlin_n,coverage,mu_rms,mu_final_error,time_to_identify_s,"
        "share_beta_valid,share_mu_identified,share_degraded,share_tire_saturation,"
        "excitation_start_s,time_to_identify_after_excitation_s,mu_abs_error_1p5s,"
        "u_sustained,share_identified_within,mu_overshoot_identified,share_within_2_uncertainty,"
        "evidence_start_s,time_to_identify_evidence_s,lower_bound_excess,lower_bound_excess_steady,"
        "lower_bound_peak_ratio,share_within_2_uncertainty_identified,peak_start_s,"
        "time_to_identify_peak_s,share_identified_after_peak\n");
  }
  for (std::size_t k = 0; k < columns.size(); ++k) {
    opt.beta_column = columns[k];
    opt.valid_column = valid_columns.empty() ? std::string() : valid_columns[k];
    const std::string label = labels.size() == columns.size() ? labels[k]
                              : columns.size() == 1          ? labels[0]
                                                             : labels[0] + ":" + columns[k];
    betamu::eval::Metrics m;
    if (!betamu::eval::evaluate(replay, truth, opt, m, error)) {
      std::cerr << error << "\n";
      return 2;
    }
    std::printf(
        "%s,%s,%zu,%.4f,%.4f,%.4f,%.4f,%zu,%.4f,%.4f,%zu,%.4f,%.4f,%.4f,%.3f,%.4f,%.4f,%.4f,%.4f,"
        "%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.4f\n",
        label.c_str(), opt.beta_column.c_str(), m.ticks, m.beta_all.rms_deg, m.beta_all.max_deg,
        m.beta_linear.rms_deg, m.beta_linear.max_deg, m.beta_linear.n, m.beta_nonlinear.rms_deg,
        m.beta_nonlinear.max_deg, m.beta_nonlinear.n, m.coverage, m.mu_rms, m.mu_final_error,
        m.time_to_identify_s, m.share_beta_valid, m.share_mu_identified, m.share_degraded,
        m.share_tire_saturation, m.excitation_start_s, m.time_to_identify_after_excitation_s,
        m.mu_abs_error_1p5s, m.u_sustained, m.share_identified_within, m.mu_overshoot_identified,
        m.share_within_2_uncertainty, m.evidence_start_s, m.time_to_identify_evidence_s,
        m.lower_bound_excess, m.lower_bound_excess_steady, m.lower_bound_peak_ratio,
        m.share_within_2_uncertainty_identified, m.peak_start_s, m.time_to_identify_peak_s,
        m.share_identified_after_peak);
  }
  if (!series_path.empty()) {
    std::vector<std::string> rcols;
    for (const char* c : {"beta_valid", "mu", "mu_identified", "tire_saturation", "degraded", "v",
                          "cornering_scale"}) {
      if (replay.column(c) >= 0) rcols.emplace_back(c);
    }
    for (std::size_t k = 0; k < columns.size(); ++k) {
      rcols.push_back(columns[k]);
      const std::string vc = valid_columns.empty() ? betamu::eval::valid_column_for(columns[k]) : valid_columns[k];
      bool have = false;
      for (const auto& c : rcols) have = have || c == vc;
      if (!have) rcols.push_back(vc);
    }
    betamu::eval::Table series;
    if (!betamu::eval::aligned_series(
            replay, truth,
            {"beta", "mu", "vx", "lat_accel", "long_accel", "yaw_rate", "alpha_f", "alpha_r",
             "steering_wheel_angle"},
            rcols, series, error) ||
        !betamu::eval::write_csv(series, series_path, error)) {
      std::cerr << error << "\n";
      return 2;
    }
  }
  return 0;
}
