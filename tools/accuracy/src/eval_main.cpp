// betamu-eval --truth TRUTH.csv --replay REPLAY.csv [--beta-column NAME] [--label L] [--header]
//
// Prints one CSV row of accuracy metrics (see metrics.hpp); --header prints the
// header row first. Exit 2 with "FILE:LINE: reason" on bad input.
#include <cstdio>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "betamu/eval/metrics.hpp"

int main(int argc, char** argv) {
  CLI::App app{"betamu-eval: beta and mu accuracy of a betamu-replay CSV against betamu-sim truth"};
  std::string truth_path, replay_path, label = "run";
  betamu::eval::EvalOptions opt;
  bool header = false;
  app.add_option("--truth", truth_path, "truth CSV written by betamu-sim")->required();
  app.add_option("--replay", replay_path, "CSV written by betamu-replay --csv")->required();
  app.add_option("--beta-column", opt.beta_column, "estimate column (beta, beta_linear, ...)");
  app.add_option("--min-speed", opt.min_speed_mps, "coverage counts ticks above this speed, m/s");
  app.add_option("--label", label, "first cell of the row");
  app.add_flag("--header", header, "print the header row first");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  betamu::eval::Table truth, replay;
  std::string error;
  if (!betamu::eval::read_csv(truth_path, truth, error) ||
      !betamu::eval::read_csv(replay_path, replay, error)) {
    std::cerr << error << "\n";
    return 2;
  }
  betamu::eval::Metrics m;
  if (!betamu::eval::evaluate(replay, truth, opt, m, error)) {
    std::cerr << error << "\n";
    return 2;
  }
  if (header) {
    std::printf(
        "label,column,ticks,beta_rms_deg,beta_max_deg,lin_rms_deg,lin_max_deg,lin_n,nonlin_rms_deg,"
        "nonlin_max_deg,nonlin_n,coverage,mu_rms,mu_final_error,time_to_identify_s,"
        "share_beta_valid,share_mu_identified,share_degraded,share_tire_saturation\n");
  }
  std::printf("%s,%s,%zu,%.4f,%.4f,%.4f,%.4f,%zu,%.4f,%.4f,%zu,%.4f,%.4f,%.4f,%.3f,%.4f,%.4f,%.4f,%.4f\n",
              label.c_str(), opt.beta_column.c_str(), m.ticks, m.beta_all.rms_deg,
              m.beta_all.max_deg, m.beta_linear.rms_deg, m.beta_linear.max_deg, m.beta_linear.n,
              m.beta_nonlinear.rms_deg, m.beta_nonlinear.max_deg, m.beta_nonlinear.n, m.coverage,
              m.mu_rms, m.mu_final_error, m.time_to_identify_s, m.share_beta_valid,
              m.share_mu_identified, m.share_degraded, m.share_tire_saturation);
  return 0;
}
