// Accuracy metrics of an estimate against the simulator's truth:
// beta RMS and max error split into the linear (|a_y| < 0.4 mu g) and the
// nonlinear region, coverage (share of ticks where the estimate is valid), mu
// error and time to identify, and the share of ticks each flag was set.
// Each estimate column is scored with its OWN validity column (valid_column_for):
//   beta            the nonlinear observer   beta_valid (BetaValid)
//   beta_linear     the linear observer      beta_linear_valid (its BetaValid, same input gating)
//   beta_kinematic  kinematic integration    beta_kinematic_valid (add_kinematic_beta: 1 where
//                                            the integration ran: speed >= min and every input
//                                            measured; it has no plausibility check of its own)
//   X (any other)   X_valid
// Host code.
#pragma once

#include <cstddef>
#include <limits>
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
  ErrorStats beta_all;         ///< every tick where the estimate is valid (its validity column)
  ErrorStats beta_linear;      ///< ... and |a_y| < 0.4 mu g (truth)
  ErrorStats beta_nonlinear;   ///< ... and |a_y| >= 0.4 mu g (truth)
  double coverage = 0.0;       ///< share of ticks with the estimate valid where the truth speed >= min speed
  double mu_rms = 0.0;         ///< RMS of mu estimate - truth over all ticks, 1
  double mu_final_error = 0.0; ///< mu estimate - truth at the last tick, 1
  double time_to_identify_s = -1.0;  ///< first time after which |mu error| <= 0.1 holds to the end, s from start (-1: never)
  double share_beta_valid = 0.0;     ///< share of ticks with the estimate valid (its validity column)
  double share_mu_identified = 0.0;
  double share_degraded = 0.0;
  double share_tire_saturation = 0.0;
  std::size_t ticks = 0;
  /// Start of the first traction phase: the first tick whose truth a_x >= excitation_share * mu g,
  /// s from start (-1: none, or the truth has no long_accel column).
  double excitation_start_s = -1.0;
  /// Time from excitation_start_s after which |mu error| <= mu_tolerance holds to the end, s
  /// (0: already within when the phase starts; -1: no phase, or never).
  double time_to_identify_after_excitation_s = -1.0;
  /// |mu estimate - truth| 1.5 s after excitation_start_s (-1: no phase, or the run ends before).
  double mu_abs_error_1p5s = -1.0;

  // Robustness-matrix metrics (docs/results.md, "Robustness matrix"). NaN where
  // a needed column is absent (the truth's u, the replay's mu_uncertainty).
  /// Largest utilisation the truth holds for at least utilisation_window_s without a
  /// break (truth column u); a run "reaches x %" when this is >= x / 100.
  double u_sustained = std::numeric_limits<double>::quiet_NaN();
  /// Share of the MuIdentified ticks with |mu - road mu| <= mu_tolerance (NaN: none identified).
  double share_identified_within = std::numeric_limits<double>::quiet_NaN();
  /// Largest mu - road mu over the MuIdentified ticks (NaN: none identified).
  double mu_overshoot_identified = std::numeric_limits<double>::quiet_NaN();
  /// Share of all ticks with |mu - road mu| <= 2 mu_uncertainty (NaN: no column mu_uncertainty).
  double share_within_2_uncertainty = std::numeric_limits<double>::quiet_NaN();
  /// First tick with evidence: truth u >= evidence_utilisation or a wheel past its force
  /// peak (a truth peak_ratio_* >= 1), s from start (-1: none; NaN: no u column).
  double evidence_start_s = std::numeric_limits<double>::quiet_NaN();
  /// From evidence_start_s to the first MuIdentified tick at or after it, s (-1: never).
  double time_to_identify_evidence_s = std::numeric_limits<double>::quiet_NaN();
  /// Share of the MuIdentified ticks with |mu - road mu| <= 2 mu_uncertainty: the rating
  /// where it claims something (NaN: none identified, or no column mu_uncertainty).
  double share_within_2_uncertainty_identified = std::numeric_limits<double>::quiet_NaN();
  /// First tick past a force peak: an axle's peak ratio (the mean of its two wheels'
  /// truth peak_ratio_*) >= 1, i.e. a traction phase's wheel pair past its slip peak or
  /// an axle past its lateral peak, s from start (-1: none; NaN: no peak_ratio columns).
  double peak_start_s = std::numeric_limits<double>::quiet_NaN();
  /// From peak_start_s to the first MuIdentified tick at or after it, s (-1: never; NaN: no peak).
  double time_to_identify_peak_s = std::numeric_limits<double>::quiet_NaN();
  /// Share of the ticks from peak_start_s until the hold ends (mu_hold_s after the last
  /// tick past a peak, or the run's end) with MuIdentified (NaN: no peak).
  double share_identified_after_peak = std::numeric_limits<double>::quiet_NaN();
  /// Largest MuLowerBound - road mu over all ticks (NaN: no column mu_lower_bound).
  double lower_bound_excess = std::numeric_limits<double>::quiet_NaN();
  /// The same without the ticks from a drop of the road's mu until lower_bound_memory_s
  /// after it (the bound keeps the old road's demonstration that long; NaN: no column).
  double lower_bound_excess_steady = std::numeric_limits<double>::quiet_NaN();
  /// Smallest MuLowerBound / P over the ticks where P >= lower_bound_min_peak, with P the
  /// truth's peak friction used, u x mu, over [t - lower_bound_window_s, t - lower_bound_lag_s]
  /// (NaN: no such tick or no column).
  double lower_bound_peak_ratio = std::numeric_limits<double>::quiet_NaN();
};

struct EvalOptions {
  std::string beta_column = "beta";   ///< estimate column of the replay CSV (beta, beta_linear, ...)
  std::string valid_column;           ///< its validity column; empty: valid_column_for(beta_column)
  double min_speed_mps = 3.0;         ///< coverage counts only ticks with |truth vx| >= this
  double linear_region_g = 0.4;       ///< |a_y| < this * mu * g is the linear region
  double mu_tolerance = 0.1;          ///< for time_to_identify
  double excitation_share = 0.5;      ///< a traction phase uses at least this share of mu g, 1
  double utilisation_window_s = 0.2;  ///< u_sustained: u held for at least this long, s
  double evidence_utilisation = 0.9;  ///< evidence_start_s: the truth's u at least this, 1
  /// share_identified_after_peak: how long evidence holds MuIdentified (observer.mu_hold_s,
  /// its default; the replay CSV does not carry the vehicle file), s
  double mu_hold_s = 30.0;
  /// lower_bound_peak_ratio: the window whose peak the bound must keep (docs/observer.md,
  /// "mu: what is published"), s
  double lower_bound_window_s = 2.0;
  /// ... ending this long before the tick: the bound's inputs are a CAN period old and its
  /// 5 Hz low-pass reaches 95 % of a step in 0.1 s, s
  double lower_bound_lag_s = 0.1;
  /// ... scored only where that peak is at least this, 1 (below, the bound is rolling
  /// resistance and noise, and a ratio of small numbers means nothing)
  double lower_bound_min_peak = 0.2;
  /// lower_bound_excess_steady: how long after a drop of the road's mu the bound may still
  /// hold the old road's demonstration: its memory, 2.0-2.25 s (MuEstimator: nine bins of
  /// 0.25 s), plus its input's lag (lower_bound_lag_s), s
  double lower_bound_memory_s = 2.35;
};

/// The validity column that gates an estimate column (table in the header
/// comment): beta -> beta_valid, beta_linear -> beta_linear_valid,
/// beta_kinematic -> beta_kinematic_valid, X -> X_valid.
std::string valid_column_for(const std::string& beta_column);

/// Appends the column beta_kinematic to a replay CSV: the pure kinematic
/// integration of the measured signals, d beta/dt = (a_y cos beta - a_x sin beta) / v - r,
/// from beta = 0 at the first tick, held at 0 while |v| < min_speed_mps (the
/// integration restarts from 0 there), one explicit Euler step per tick with
/// the tick's measurements; a tick with a missing measurement (empty cell)
/// holds beta. Also appends beta_kinematic_valid: 1 at a tick where the
/// integration ran (|v| >= min_speed_mps and every input measured), else 0.
/// Needs the columns t, v, yaw_rate_meas, lat_accel_meas,
/// long_accel_meas; returns false with error when one is missing.
bool add_kinematic_beta(Table& replay, const EvalOptions& opt, std::string& error);

/// The replay's ticks with the truth beside them, for plots: columns t (s from
/// the first tick), then true_<c> for each truth column c (interpolated at the
/// tick), then the replay columns asked for. A truth column the truth lacks is
/// left out; a missing replay column is an error.
bool aligned_series(const Table& replay, const Table& truth,
                    const std::vector<std::string>& truth_columns,
                    const std::vector<std::string>& replay_columns, Table& out,
                    std::string& error);

/// Writes a table as CSV (%.6g per cell, an empty cell for NaN).
bool write_csv(const Table& t, const std::string& path, std::string& error);

/// Compares a replay CSV (t, <beta column>, <its validity column>, mu, ...) with the
/// truth CSV (t, beta, mu, lat_accel, vx). Returns false with error when a
/// needed column is missing.
bool evaluate(const Table& replay, const Table& truth, const EvalOptions& opt, Metrics& out,
              std::string& error);

/// The metrics of a recorded drive (real data: the truth has beta, lat_accel,
/// vx but no mu). Every share and range is NaN where the replay CSV lacks the
/// column (an older replay, or a field not published yet): printed as n/a.
struct RecordedMetrics {
  std::size_t ticks = 0;          ///< replay ticks in the window
  ErrorStats beta;                ///< over the ticks with BetaValid
  double coverage = 0.0;          ///< share of the ticks with |truth vx| >= min speed that have BetaValid
  double mu_min = 0.0, mu_max = 0.0;   ///< RoadFriction range over the window
  double mu_clamp_distance = 0.0;      ///< smallest distance of RoadFriction to its clamps, 1
  std::size_t high_g_ticks = 0;        ///< corner ticks: the truth's a_y averaged over the
                                       ///< high_g_window_s before the tick, in magnitude >= high_g_g g
  double lower_bound_min_high_g = 0.0; ///< smallest MuLowerBound over those ticks (NaN: none or no column)
  double lower_bound_mean_high_g = 0.0;  ///< its mean there
  double share_mu_identified = 0.0, share_mu_from_lateral = 0.0, share_mu_held = 0.0;
  double scale_min = 0.0, scale_max = 0.0, scale_final = 0.0;  ///< cornering_scale over the window
  double scale_settle_s = 0.0;  ///< from the window's first tick to the first tick after which
                                ///< |scale - final| <= scale_settle_band * final holds to the end, s
};

struct RecordedOptions {
  double from_s = -1.0e300;  ///< window: replay ticks with from_s <= t < to_s (the CSVs' own clock, s)
  double to_s = 1.0e300;
  double min_speed_mps = 3.0;      ///< coverage counts only ticks with |truth vx| >= this
  double high_g_g = 1.0;           ///< the "corner" ticks for MuLowerBound: |sustained a_y| >= this * g
  /// ... a_y sustained: the truth's a_y averaged over this window before the tick, s. A
  /// recorded accelerometer carries body vibration of several m/s^2 at 10-30 Hz that no
  /// tire force makes (the body moves on its springs); a car that held 1 g over 0.5 s (the
  /// time a 1 Hz steering input needs to build up the force) has shown the grip, a single
  /// 1 g sample has not.
  double high_g_window_s = 0.5;
  double mu_clamp_lo = 0.05;       ///< RoadFriction's clamps (mu_identifier.hpp kMuMin / kMuMax)
  double mu_clamp_hi = 2.0;
  double scale_settle_band = 0.02; ///< settled: within this share of the final scale
};

/// Scores a replay CSV (t, beta, beta_valid, mu; optional mu_identified,
/// mu_from_lateral, mu_held, mu_lower_bound, cornering_scale) against a
/// recorded drive's truth (t, beta, lat_accel, vx) over a time window.
/// Returns false with error when a needed column is missing or the window
/// holds no tick.
bool evaluate_recorded(const Table& replay, const Table& truth, const RecordedOptions& opt,
                       RecordedMetrics& out, std::string& error);

}  // namespace betamu::eval
