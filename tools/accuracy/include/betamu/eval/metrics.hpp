// Accuracy metrics of an estimate against the simulator's truth (issue 7):
// beta RMS and max error split into the linear (|a_y| < 0.4 mu g) and the
// nonlinear region, coverage (share of ticks with BetaValid), mu error and
// time to identify, and the share of ticks each flag was set. Host code.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace betamu::eval {

/// A CSV table with a header row; every cell a number.
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  /// Index of a column, or -1.
  int column(const std::string& name) const;
};

/// Reads a numeric CSV file with a header row; an empty cell is NaN (no
/// value). On failure returns false with
/// error "FILE:LINE: reason" (or "FILE: reason").
bool read_csv(const std::string& path, Table& out, std::string& error);
bool parse_csv(const std::string& text, const std::string& file, Table& out, std::string& error);

/// Linear interpolation of column `col` of a table sorted by column `tcol`
/// at time t (clamped to the ends).
double interpolate(const Table& t, int tcol, int col, double time_s);

struct ErrorStats {
  std::size_t n = 0;       ///< samples counted
  double rms_deg = 0.0;    ///< root mean square error, deg
  double max_deg = 0.0;    ///< largest absolute error, deg
};

struct Metrics {
  ErrorStats beta_all;         ///< every tick with BetaValid
  ErrorStats beta_linear;      ///< ... and |a_y| < 0.4 mu g (truth)
  ErrorStats beta_nonlinear;   ///< ... and |a_y| >= 0.4 mu g (truth)
  double coverage = 0.0;       ///< share of ticks with BetaValid where the truth speed >= min speed
  double mu_rms = 0.0;         ///< RMS of mu estimate - truth over all ticks, 1
  double mu_final_error = 0.0; ///< mu estimate - truth at the last tick, 1
  double time_to_identify_s = -1.0;  ///< first time after which |mu error| <= 0.1 holds to the end, s from start (-1: never)
  double share_beta_valid = 0.0;
  double share_mu_identified = 0.0;
  double share_degraded = 0.0;
  double share_tire_saturation = 0.0;
  std::size_t ticks = 0;
};

struct EvalOptions {
  std::string beta_column = "beta";   ///< estimate column of the replay CSV (beta, beta_linear, ...)
  double min_speed_mps = 3.0;         ///< coverage counts only ticks with |truth vx| >= this
  double linear_region_g = 0.4;       ///< |a_y| < this * mu * g is the linear region
  double mu_tolerance = 0.1;          ///< for time_to_identify
};

/// Compares a replay CSV (t, <beta column>, mu, beta_valid, ...) with the
/// truth CSV (t, beta, mu, lat_accel, vx). Returns false with error when a
/// needed column is missing.
bool evaluate(const Table& replay, const Table& truth, const EvalOptions& opt, Metrics& out,
              std::string& error);

}  // namespace betamu::eval
