#include "betamu/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace betamu::eval {

namespace {
constexpr double kG = 9.80665;          ///< m/s^2
constexpr double kRadToDeg = 57.29577951308232;

void add(ErrorStats& s, double err_rad, double& sum_sq) {
  const double e = std::fabs(err_rad) * kRadToDeg;
  ++s.n;
  sum_sq += e * e;
  s.max_deg = std::max(s.max_deg, e);
}

void finish(ErrorStats& s, double sum_sq) {
  s.rms_deg = s.n > 0 ? std::sqrt(sum_sq / static_cast<double>(s.n)) : 0.0;
}
}  // namespace

int Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<int>(i);
  }
  return -1;
}

bool parse_csv(const std::string& text, const std::string& file, Table& out, std::string& error) {
  // One pass over the text with pointers (the truth CSVs have millions of cells).
  Table t;
  const char* p = text.c_str();
  const char* const end = p + text.size();
  std::size_t lineno = 0;
  std::vector<double> row;
  while (p < end) {
    ++lineno;
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    if (eol == nullptr) eol = end;
    const char* line_end = eol;
    if (line_end > p && line_end[-1] == '\r') --line_end;
    const char* q = p;
    p = eol < end ? eol + 1 : end;
    if (line_end == q) continue;  // empty line
    if (t.columns.empty()) {
      std::string cell;
      for (const char* c = q;; ++c) {
        if (c == line_end || *c == ',') {
          t.columns.push_back(cell);
          cell.clear();
          if (c == line_end) break;
        } else {
          cell.push_back(*c);
        }
      }
      continue;
    }
    row.clear();
    row.reserve(t.columns.size());
    bool done = false;
    while (!done) {
      const char* comma = q;
      while (comma < line_end && *comma != ',') ++comma;
      done = comma == line_end;
      if (comma == q) {  // no value (e.g. the age of a frame never received)
        row.push_back(std::numeric_limits<double>::quiet_NaN());
      } else {
        char* stop = nullptr;
        const double v = std::strtod(q, &stop);
        if (stop != comma) {
          error = file + ":" + std::to_string(lineno) + ": not a number: '" + std::string(q, comma) + "'";
          return false;
        }
        row.push_back(v);
      }
      q = comma + 1;
    }
    if (row.size() != t.columns.size()) {
      error = file + ":" + std::to_string(lineno) + ": expected " + std::to_string(t.columns.size()) +
              " cells, got " + std::to_string(row.size());
      return false;
    }
    t.rows.push_back(row);
  }
  if (t.columns.empty()) {
    error = file + ": no header row";
    return false;
  }
  out = std::move(t);
  return true;
}

bool read_csv(const std::string& path, Table& out, std::string& error) {
  std::ifstream in(path);
  if (!in) {
    error = path + ": cannot open file";
    return false;
  }
  std::stringstream s;
  s << in.rdbuf();
  return parse_csv(s.str(), path, out, error);
}

double interpolate(const Table& t, int tcol, int col, double time_s) {
  const auto& r = t.rows;
  if (r.empty()) return 0.0;
  const auto tc = static_cast<std::size_t>(tcol);
  const auto cc = static_cast<std::size_t>(col);
  if (time_s <= r.front()[tc]) return r.front()[cc];
  if (time_s >= r.back()[tc]) return r.back()[cc];
  const auto it = std::lower_bound(r.begin(), r.end(), time_s,
                                   [tc](const std::vector<double>& row, double v) { return row[tc] < v; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double dt = b[tc] - a[tc];
  if (dt <= 0.0) return b[cc];
  const double w = (time_s - a[tc]) / dt;
  return a[cc] + w * (b[cc] - a[cc]);
}

std::string valid_column_for(const std::string& beta_column) {
  if (beta_column == "beta") return "beta_valid";
  return beta_column + "_valid";
}

bool add_kinematic_beta(Table& replay, const EvalOptions& opt, std::string& error) {
  const int ct = replay.column("t"), cv = replay.column("v"), cr = replay.column("yaw_rate_meas");
  const int cay = replay.column("lat_accel_meas"), cax = replay.column("long_accel_meas");
  const struct { int idx; const char* name; } need[] = {
      {ct, "t"}, {cv, "v"}, {cr, "yaw_rate_meas"}, {cay, "lat_accel_meas"}, {cax, "long_accel_meas"}};
  for (const auto& n : need) {
    if (n.idx < 0) {
      error = std::string("replay CSV has no column '") + n.name + "'";
      return false;
    }
  }
  if (replay.column("beta_kinematic") >= 0) {
    if (replay.column("beta_kinematic_valid") >= 0) return true;
    error = "replay CSV has a column 'beta_kinematic' but no 'beta_kinematic_valid'";
    return false;
  }
  replay.columns.push_back("beta_kinematic");
  replay.columns.push_back("beta_kinematic_valid");
  double beta = 0.0;
  double last_t = 0.0;
  bool first = true;
  for (auto& row : replay.rows) {
    const double t = row[static_cast<std::size_t>(ct)];
    const double v = row[static_cast<std::size_t>(cv)];
    const double r = row[static_cast<std::size_t>(cr)];
    const double ay = row[static_cast<std::size_t>(cay)];
    const double ax = row[static_cast<std::size_t>(cax)];
    const double dt = first ? 0.0 : t - last_t;
    first = false;
    last_t = t;
    bool running = false;
    if (!std::isfinite(v) || !std::isfinite(r) || !std::isfinite(ay) || !std::isfinite(ax)) {
      // Missing measurement: hold.
    } else if (std::fabs(v) < opt.min_speed_mps) {
      beta = 0.0;
    } else {
      running = true;
      if (dt > 0.0) beta += dt * ((ay * std::cos(beta) - ax * std::sin(beta)) / v - r);
    }
    row.push_back(beta);
    row.push_back(running ? 1.0 : 0.0);
  }
  return true;
}

bool aligned_series(const Table& replay, const Table& truth,
                    const std::vector<std::string>& truth_columns,
                    const std::vector<std::string>& replay_columns, Table& out,
                    std::string& error) {
  const int rt = replay.column("t"), tt = truth.column("t");
  if (rt < 0 || tt < 0) {
    error = std::string(rt < 0 ? "replay" : "truth") + " CSV has no column 't'";
    return false;
  }
  std::vector<int> tcols, rcols;
  Table t;
  t.columns.push_back("t");
  for (const auto& c : truth_columns) {
    const int i = truth.column(c);
    if (i < 0) continue;
    tcols.push_back(i);
    t.columns.push_back("true_" + c);
  }
  for (const auto& c : replay_columns) {
    const int i = replay.column(c);
    if (i < 0) {
      error = "replay CSV has no column '" + c + "'";
      return false;
    }
    rcols.push_back(i);
    t.columns.push_back(c);
  }
  const double t0 = replay.rows.empty() ? 0.0 : replay.rows.front()[static_cast<std::size_t>(rt)];
  t.rows.reserve(replay.rows.size());
  for (const auto& row : replay.rows) {
    const double time = row[static_cast<std::size_t>(rt)];
    std::vector<double> r;
    r.reserve(t.columns.size());
    r.push_back(time - t0);
    for (int i : tcols) r.push_back(interpolate(truth, tt, i, time));
    for (int i : rcols) r.push_back(row[static_cast<std::size_t>(i)]);
    t.rows.push_back(std::move(r));
  }
  out = std::move(t);
  return true;
}

bool write_csv(const Table& t, const std::string& path, std::string& error) {
  std::ofstream f(path);
  if (!f) {
    error = path + ": cannot write file";
    return false;
  }
  for (std::size_t i = 0; i < t.columns.size(); ++i) f << (i ? "," : "") << t.columns[i];
  f << "\n";
  char buf[32];
  for (const auto& row : t.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) f << ',';
      if (std::isfinite(row[i])) {
        std::snprintf(buf, sizeof buf, "%.6g", row[i]);
        f << buf;
      }
    }
    f << "\n";
  }
  if (!f) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

namespace {

/// The robustness-matrix metrics of Metrics (their comments); the columns were checked
/// by evaluate() except the optional ones.
void robustness_metrics(const Table& replay, const Table& truth, const EvalOptions& opt,
                        Metrics& m) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const int tt = truth.column("t"), tmu = truth.column("mu"), tu = truth.column("u");
  const int rt = replay.column("t"), rmu = replay.column("mu"), rmi = replay.column("mu_identified");
  const int runc = replay.column("mu_uncertainty");
  std::vector<int> tpeak;
  for (const char* c : {"peak_ratio_fl", "peak_ratio_fr", "peak_ratio_rl", "peak_ratio_rr"}) {
    if (truth.column(c) >= 0) tpeak.push_back(truth.column(c));
  }
  const auto T = [](int c) { return static_cast<std::size_t>(c); };
  // Sustained utilisation over the truth rows (largest window minimum).
  if (tu >= 0 && truth.rows.size() >= 2) {
    double best = 0.0;
    std::vector<std::size_t> dq;
    std::size_t head = 0, start = 0;
    const auto& R = truth.rows;
    for (std::size_t i = 0; i < R.size(); ++i) {
      while (dq.size() > head && R[dq.back()][T(tu)] >= R[i][T(tu)]) dq.pop_back();
      dq.push_back(i);
      while (start + 1 <= i && R[i][T(tt)] - R[start + 1][T(tt)] >= opt.utilisation_window_s - 1e-9) ++start;
      while (dq[head] < start) ++head;
      if (R[i][T(tt)] - R[start][T(tt)] >= opt.utilisation_window_s - 1e-9) best = std::max(best, R[dq[head]][T(tu)]);
    }
    m.u_sustained = best;
  }
  // Evidence: the first truth row with u >= evidence_utilisation or a wheel past its peak.
  double t_evidence = -1.0;
  if (tu >= 0) {
    for (const auto& row : truth.rows) {
      bool ev = row[T(tu)] >= opt.evidence_utilisation;
      for (int c : tpeak) ev = ev || row[T(c)] >= 1.0;
      if (ev) {
        t_evidence = row[T(tt)];
        break;
      }
    }
  }
  // Past a force peak: an axle's mean peak ratio >= 1 (the first and the last such row).
  double t_peak = -1.0, t_peak_last = -1.0;
  if (tpeak.size() == 4) {
    for (const auto& row : truth.rows) {
      const double front = 0.5 * (row[T(tpeak[0])] + row[T(tpeak[1])]);
      const double rear = 0.5 * (row[T(tpeak[2])] + row[T(tpeak[3])]);
      if (front >= 1.0 || rear >= 1.0) {
        if (t_peak < 0.0) t_peak = row[T(tt)];
        t_peak_last = row[T(tt)];
      }
    }
  }
  std::size_t n_after = 0, n_after_mi = 0, n_mi_unc = 0, n_mi_unc_within = 0;
  double t_first_mi_peak = -1.0;
  std::size_t n_mi = 0, n_mi_within = 0, n_unc = 0, n_unc_within = 0;
  double overshoot = -std::numeric_limits<double>::infinity();
  double t_first_mi_after = -1.0;
  const double t0 = replay.rows.empty() ? 0.0 : replay.rows.front()[T(rt)];
  for (const auto& row : replay.rows) {
    const double t = row[T(rt)];
    const double mu_true = interpolate(truth, tt, tmu, t);
    const double err = row[T(rmu)] - mu_true;
    const bool mi = row[T(rmi)] != 0.0 && std::isfinite(row[T(rmi)]);
    if (mi) {
      ++n_mi;
      n_mi_within += std::fabs(err) <= opt.mu_tolerance ? 1 : 0;
      overshoot = std::max(overshoot, err);
      if (t_evidence >= 0.0 && t_first_mi_after < 0.0 && t >= t_evidence) t_first_mi_after = t;
      if (t_peak >= 0.0 && t_first_mi_peak < 0.0 && t >= t_peak) t_first_mi_peak = t;
    }
    if (t_peak >= 0.0 && t >= t_peak && t <= t_peak_last + opt.mu_hold_s) {
      ++n_after;
      n_after_mi += mi ? 1 : 0;
    }
    if (runc >= 0 && std::isfinite(row[T(runc)])) {
      const bool in = std::fabs(err) <= 2.0 * row[T(runc)];
      ++n_unc;
      n_unc_within += in ? 1 : 0;
      if (mi) {
        ++n_mi_unc;
        n_mi_unc_within += in ? 1 : 0;
      }
    }
  }
  if (n_mi > 0) {
    m.share_identified_within = static_cast<double>(n_mi_within) / static_cast<double>(n_mi);
    m.mu_overshoot_identified = overshoot;
  }
  if (runc >= 0) m.share_within_2_uncertainty = n_unc > 0 ? static_cast<double>(n_unc_within) / static_cast<double>(n_unc) : nan;
  if (n_mi_unc > 0) {
    m.share_within_2_uncertainty_identified =
        static_cast<double>(n_mi_unc_within) / static_cast<double>(n_mi_unc);
  }
  if (tpeak.size() == 4) {
    m.peak_start_s = t_peak >= 0.0 ? t_peak - t0 : -1.0;
    if (t_peak >= 0.0) {
      m.time_to_identify_peak_s = t_first_mi_peak >= 0.0 ? t_first_mi_peak - t_peak : -1.0;
      m.share_identified_after_peak =
          n_after > 0 ? static_cast<double>(n_after_mi) / static_cast<double>(n_after) : nan;
    }
  }
  // MuLowerBound against the road and against the friction the truth used.
  const int rlb = replay.column("mu_lower_bound");
  if (rlb >= 0) {
    double excess = -std::numeric_limits<double>::infinity(), excess_steady = excess;
    double ratio = std::numeric_limits<double>::infinity();
    double t_drop = -1.0e300;  // last drop of the road's mu, truth clock
    std::size_t k_drop = 0;    // truth rows scanned for drops
    std::size_t lo = 0;        // first truth row of the window
    for (const auto& row : replay.rows) {
      const double t = row[T(rt)];
      const double lb = row[T(rlb)];
      if (!std::isfinite(lb)) continue;
      while (k_drop + 1 < truth.rows.size() && truth.rows[k_drop + 1][T(tt)] <= t) {
        if (truth.rows[k_drop + 1][T(tmu)] < truth.rows[k_drop][T(tmu)] - 1e-9) {
          t_drop = truth.rows[k_drop + 1][T(tt)];
        }
        ++k_drop;
      }
      const double e = lb - interpolate(truth, tt, tmu, t);
      excess = std::max(excess, e);
      if (t - t_drop > opt.lower_bound_memory_s) excess_steady = std::max(excess_steady, e);
      if (tu < 0) continue;
      const double w0 = t - opt.lower_bound_window_s, w1 = t - opt.lower_bound_lag_s;
      while (lo < truth.rows.size() && truth.rows[lo][T(tt)] < w0) ++lo;
      double peak = 0.0;
      for (std::size_t i = lo; i < truth.rows.size() && truth.rows[i][T(tt)] <= w1; ++i) {
        peak = std::max(peak, truth.rows[i][T(tu)] * truth.rows[i][T(tmu)]);
      }
      if (peak >= opt.lower_bound_min_peak) ratio = std::min(ratio, lb / peak);
    }
    if (std::isfinite(excess)) m.lower_bound_excess = excess;
    if (std::isfinite(excess_steady)) m.lower_bound_excess_steady = excess_steady;
    if (std::isfinite(ratio)) m.lower_bound_peak_ratio = ratio;
  }
  if (tu >= 0) {
    m.evidence_start_s = t_evidence >= 0.0 ? t_evidence - t0 : -1.0;
    m.time_to_identify_evidence_s = t_evidence >= 0.0 && t_first_mi_after >= 0.0 ? t_first_mi_after - t_evidence : -1.0;
  }
}

}  // namespace

bool evaluate(const Table& replay, const Table& truth, const EvalOptions& opt, Metrics& out,
              std::string& error) {
  const int rt = replay.column("t"), rb = replay.column(opt.beta_column), rmu = replay.column("mu");
  const std::string valid_name = opt.valid_column.empty() ? valid_column_for(opt.beta_column) : opt.valid_column;
  const int rv = replay.column(valid_name), rmi = replay.column("mu_identified");
  const int rdg = replay.column("degraded"), rts = replay.column("tire_saturation");
  const int tt = truth.column("t"), tb = truth.column("beta"), tmu = truth.column("mu");
  const int tay = truth.column("lat_accel"), tvx = truth.column("vx");
  const int tax = truth.column("long_accel");  // optional: the traction phase
  const struct { int idx; const char* name; const char* which; } need[] = {
      {rt, "t", "replay"}, {rb, opt.beta_column.c_str(), "replay"}, {rmu, "mu", "replay"},
      {rv, valid_name.c_str(), "replay"}, {rmi, "mu_identified", "replay"}, {rdg, "degraded", "replay"},
      {rts, "tire_saturation", "replay"}, {tt, "t", "truth"}, {tb, "beta", "truth"},
      {tmu, "mu", "truth"}, {tay, "lat_accel", "truth"}, {tvx, "vx", "truth"}};
  for (const auto& n : need) {
    if (n.idx < 0) {
      error = std::string(n.which) + " CSV has no column '" + n.name + "'";
      return false;
    }
  }
  Metrics m;
  double sq_all = 0, sq_lin = 0, sq_non = 0, sq_mu = 0;
  std::size_t fast = 0, fast_valid = 0;
  std::size_t n_valid = 0, n_mi = 0, n_dg = 0, n_ts = 0;
  double t_start = 0.0, last_bad_t = -1.0;
  bool first = true, any_bad = false;
  double last_mu_err = 0.0;
  double t_exc = -1.0;           // start of the first traction phase, absolute s
  double last_bad_after_exc = -1.0;  // last tick at or after t_exc with |mu error| > tolerance
  for (const auto& row : replay.rows) {
    const double t = row[static_cast<std::size_t>(rt)];
    if (first) {
      t_start = t;
      first = false;
    }
    const double flag = row[static_cast<std::size_t>(rv)];
    const bool valid = std::isfinite(flag) && flag != 0.0;  // an empty cell is not valid
    const double beta_true = interpolate(truth, tt, tb, t);
    const double mu_true = interpolate(truth, tt, tmu, t);
    const double ay = interpolate(truth, tt, tay, t);
    const double vx = interpolate(truth, tt, tvx, t);
    ++m.ticks;
    n_valid += valid ? 1 : 0;
    n_mi += row[static_cast<std::size_t>(rmi)] != 0.0 ? 1 : 0;
    n_dg += row[static_cast<std::size_t>(rdg)] != 0.0 ? 1 : 0;
    n_ts += row[static_cast<std::size_t>(rts)] != 0.0 ? 1 : 0;
    if (std::fabs(vx) >= opt.min_speed_mps) {
      ++fast;
      fast_valid += valid ? 1 : 0;
    }
    const double mu_err = row[static_cast<std::size_t>(rmu)] - mu_true;
    sq_mu += mu_err * mu_err;
    last_mu_err = mu_err;
    if (std::fabs(mu_err) > opt.mu_tolerance) {
      last_bad_t = t;
      any_bad = true;
    }
    if (tax >= 0) {
      if (t_exc < 0.0 && interpolate(truth, tt, tax, t) >= opt.excitation_share * mu_true * kG) {
        t_exc = t;
      }
      if (t_exc >= 0.0) {
        if (std::fabs(mu_err) > opt.mu_tolerance) last_bad_after_exc = t;
        if (m.mu_abs_error_1p5s < 0.0 && t >= t_exc + 1.5 - 1e-9) {
          m.mu_abs_error_1p5s = std::fabs(mu_err);
        }
      }
    }
    if (!valid) continue;
    const double err = row[static_cast<std::size_t>(rb)] - beta_true;
    add(m.beta_all, err, sq_all);
    if (std::fabs(ay) < opt.linear_region_g * mu_true * kG) {
      add(m.beta_linear, err, sq_lin);
    } else {
      add(m.beta_nonlinear, err, sq_non);
    }
  }
  finish(m.beta_all, sq_all);
  finish(m.beta_linear, sq_lin);
  finish(m.beta_nonlinear, sq_non);
  const double n = m.ticks > 0 ? static_cast<double>(m.ticks) : 1.0;
  m.coverage = fast > 0 ? static_cast<double>(fast_valid) / static_cast<double>(fast) : 0.0;
  m.mu_rms = std::sqrt(sq_mu / n);
  m.mu_final_error = last_mu_err;
  if (m.ticks > 0) {
    if (!any_bad) {
      m.time_to_identify_s = 0.0;
    } else if (std::fabs(last_mu_err) <= opt.mu_tolerance) {
      m.time_to_identify_s = last_bad_t - t_start;
    }
  }
  if (t_exc >= 0.0) {
    m.excitation_start_s = t_exc - t_start;
    if (last_bad_after_exc < 0.0) {
      m.time_to_identify_after_excitation_s = 0.0;
    } else if (std::fabs(last_mu_err) <= opt.mu_tolerance) {
      m.time_to_identify_after_excitation_s = last_bad_after_exc - t_exc;
    }
  }
  robustness_metrics(replay, truth, opt, m);
  m.share_beta_valid = static_cast<double>(n_valid) / n;
  m.share_mu_identified = static_cast<double>(n_mi) / n;
  m.share_degraded = static_cast<double>(n_dg) / n;
  m.share_tire_saturation = static_cast<double>(n_ts) / n;
  out = m;
  return true;
}

bool evaluate_recorded(const Table& replay, const Table& truth, const RecordedOptions& opt,
                       RecordedMetrics& out, std::string& error) {
  const int rt = replay.column("t"), rb = replay.column("beta"), rv = replay.column("beta_valid");
  const int rmu = replay.column("mu");
  const int tt = truth.column("t"), tb = truth.column("beta"), tay = truth.column("lat_accel");
  const int tvx = truth.column("vx");
  const struct { int idx; const char* name; const char* which; } need[] = {
      {rt, "t", "replay"}, {rb, "beta", "replay"}, {rv, "beta_valid", "replay"}, {rmu, "mu", "replay"},
      {tt, "t", "truth"}, {tb, "beta", "truth"}, {tay, "lat_accel", "truth"}, {tvx, "vx", "truth"}};
  for (const auto& n : need) {
    if (n.idx < 0) {
      error = std::string(n.which) + " CSV has no column '" + n.name + "'";
      return false;
    }
  }
  // Optional columns: absent -> NaN (n/a).
  const int rmi = replay.column("mu_identified"), rml = replay.column("mu_from_lateral");
  const int rmh = replay.column("mu_held"), rlb = replay.column("mu_lower_bound");
  const int rcs = replay.column("cornering_scale");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto at = [](const std::vector<double>& row, int c) { return row[static_cast<std::size_t>(c)]; };
  RecordedMetrics m;
  m.mu_min = m.scale_min = std::numeric_limits<double>::infinity();
  m.mu_max = m.scale_max = -std::numeric_limits<double>::infinity();
  m.lower_bound_min_high_g = std::numeric_limits<double>::infinity();
  double sq = 0.0, lb_sum = 0.0;
  std::size_t fast = 0, fast_valid = 0, n_mi = 0, n_ml = 0, n_mh = 0;
  std::vector<std::pair<double, double>> scale;  // (t, scale) in the window
  // The truth's a_y averaged over [t - high_g_window_s, t] (prefix sums of the
  // trapezoids over the truth rows).
  std::vector<double> ay_int(truth.rows.size(), 0.0);
  for (std::size_t i = 1; i < truth.rows.size(); ++i) {
    const auto& a = truth.rows[i - 1];
    const auto& b = truth.rows[i];
    const double ya = std::isfinite(at(a, tay)) ? at(a, tay) : 0.0;
    const double yb = std::isfinite(at(b, tay)) ? at(b, tay) : 0.0;
    ay_int[i] = ay_int[i - 1] + 0.5 * (ya + yb) * (at(b, tt) - at(a, tt));
  }
  const auto ay_integral = [&](double time) {  // integral of a_y from the first truth row to time
    if (truth.rows.empty()) return 0.0;
    const auto it = std::upper_bound(truth.rows.begin(), truth.rows.end(), time,
                                     [&](double x, const std::vector<double>& r) { return x < at(r, tt); });
    if (it == truth.rows.begin()) return 0.0;
    const std::size_t i = static_cast<std::size_t>(it - truth.rows.begin()) - 1;
    return ay_int[i] + 0.5 * (at(truth.rows[i], tay) + interpolate(truth, tt, tay, time)) * (time - at(truth.rows[i], tt));
  };
  const auto sustained_ay = [&](double time) {
    const double w = opt.high_g_window_s;
    if (!(w > 0.0)) return interpolate(truth, tt, tay, time);
    return (ay_integral(time) - ay_integral(time - w)) / w;
  };
  for (const auto& row : replay.rows) {
    const double t = at(row, rt);
    if (!(t >= opt.from_s && t < opt.to_s)) continue;
    ++m.ticks;
    const double flag = at(row, rv);
    const bool valid = std::isfinite(flag) && flag != 0.0;
    if (std::fabs(interpolate(truth, tt, tvx, t)) >= opt.min_speed_mps) {
      ++fast;
      fast_valid += valid ? 1 : 0;
    }
    if (valid) add(m.beta, at(row, rb) - interpolate(truth, tt, tb, t), sq);
    const double mu = at(row, rmu);
    m.mu_min = std::min(m.mu_min, mu);
    m.mu_max = std::max(m.mu_max, mu);
    if (rmi >= 0 && at(row, rmi) != 0.0) ++n_mi;
    if (rml >= 0 && at(row, rml) != 0.0) ++n_ml;
    if (rmh >= 0 && at(row, rmh) != 0.0) ++n_mh;
    if (std::fabs(sustained_ay(t)) >= opt.high_g_g * kG) {
      ++m.high_g_ticks;
      if (rlb >= 0) {
        m.lower_bound_min_high_g = std::min(m.lower_bound_min_high_g, at(row, rlb));
        lb_sum += at(row, rlb);
      }
    }
    if (rcs >= 0) scale.emplace_back(t, at(row, rcs));
  }
  if (m.ticks == 0) {
    error = "no replay tick in the window";
    return false;
  }
  finish(m.beta, sq);
  const double n = static_cast<double>(m.ticks);
  m.coverage = fast > 0 ? static_cast<double>(fast_valid) / static_cast<double>(fast) : 0.0;
  m.mu_clamp_distance = std::min(m.mu_min - opt.mu_clamp_lo, opt.mu_clamp_hi - m.mu_max);
  if (rlb < 0 || m.high_g_ticks == 0) {
    m.lower_bound_min_high_g = nan;
    m.lower_bound_mean_high_g = nan;
  } else {
    m.lower_bound_mean_high_g = lb_sum / static_cast<double>(m.high_g_ticks);
  }
  m.share_mu_identified = rmi >= 0 ? static_cast<double>(n_mi) / n : nan;
  m.share_mu_from_lateral = rml >= 0 ? static_cast<double>(n_ml) / n : nan;
  m.share_mu_held = rmh >= 0 ? static_cast<double>(n_mh) / n : nan;
  if (scale.empty()) {
    m.scale_min = m.scale_max = m.scale_final = m.scale_settle_s = nan;
  } else {
    m.scale_final = scale.back().second;
    double settle_t = scale.front().first;
    for (const auto& [t, s] : scale) {
      m.scale_min = std::min(m.scale_min, s);
      m.scale_max = std::max(m.scale_max, s);
      if (std::fabs(s - m.scale_final) > opt.scale_settle_band * std::fabs(m.scale_final)) settle_t = t;
    }
    // The tick after the last one outside the band (the window's first tick when none was).
    m.scale_settle_s = settle_t - scale.front().first;
  }
  out = m;
  return true;
}

}  // namespace betamu::eval
