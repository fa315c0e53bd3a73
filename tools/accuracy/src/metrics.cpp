#include "betamu/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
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
  Table t;
  std::istringstream in(text);
  std::string line;
  std::size_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (t.columns.empty()) {
      t.columns = cells;
      continue;
    }
    if (cells.size() != t.columns.size()) {
      error = file + ":" + std::to_string(lineno) + ": expected " +
              std::to_string(t.columns.size()) + " cells, got " + std::to_string(cells.size());
      return false;
    }
    std::vector<double> row;
    row.reserve(cells.size());
    for (const auto& c : cells) {
      if (c.empty()) {  // no value (e.g. the age of a frame never received)
        row.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      if (c.empty() || end == nullptr || *end != '\0') {
        error = file + ":" + std::to_string(lineno) + ": not a number: '" + c + "'";
        return false;
      }
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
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

bool evaluate(const Table& replay, const Table& truth, const EvalOptions& opt, Metrics& out,
              std::string& error) {
  const int rt = replay.column("t"), rb = replay.column(opt.beta_column), rmu = replay.column("mu");
  const int rv = replay.column("beta_valid"), rmi = replay.column("mu_identified");
  const int rdg = replay.column("degraded"), rts = replay.column("tire_saturation");
  const int tt = truth.column("t"), tb = truth.column("beta"), tmu = truth.column("mu");
  const int tay = truth.column("lat_accel"), tvx = truth.column("vx");
  const struct { int idx; const char* name; const char* which; } need[] = {
      {rt, "t", "replay"}, {rb, opt.beta_column.c_str(), "replay"}, {rmu, "mu", "replay"},
      {rv, "beta_valid", "replay"}, {rmi, "mu_identified", "replay"}, {rdg, "degraded", "replay"},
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
  for (const auto& row : replay.rows) {
    const double t = row[static_cast<std::size_t>(rt)];
    if (first) {
      t_start = t;
      first = false;
    }
    const bool valid = row[static_cast<std::size_t>(rv)] != 0.0;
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
  m.share_beta_valid = static_cast<double>(n_valid) / n;
  m.share_mu_identified = static_cast<double>(n_mi) / n;
  m.share_degraded = static_cast<double>(n_dg) / n;
  m.share_tire_saturation = static_cast<double>(n_ts) / n;
  out = m;
  return true;
}

}  // namespace betamu::eval
