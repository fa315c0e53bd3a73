// Helpers of the accuracy-target tests.
#pragma once
#include <cmath>
#include <deque>
#include <utility>
#include <cstdio>
#include <string>

#include "scenario_run.hpp"

#include <CppUTest/TestHarness.h>

using betamu::accuracy::ScenarioRun;

namespace {
ScenarioRun run_named(const std::string& name, float mu_default = -1.0f, bool check_coverage = true) {
  betamu::Params p;
  std::string err;
  if (!betamu::accuracy::default_vehicle(p, err)) FAIL(err.c_str());
  if (mu_default > 0.0f) p.tire.mu_default = mu_default;
  ScenarioRun r;
  if (!betamu::accuracy::run_scenario(name, p, r, err)) FAIL(err.c_str());
  std::printf("\n  %-30s nonlinear RMS %.3f max %.3f (nonlinear region %.3f, n %zu) | linear RMS %.3f "
              "max %.3f (nonlinear region %.3f) | ratio %.2f | mu identified %.2f of the time",
              name.c_str(), r.nonlinear.beta_all.rms_deg, r.nonlinear.beta_all.max_deg,
              r.nonlinear.beta_nonlinear.rms_deg, r.nonlinear.beta_nonlinear.n,
              r.linear.beta_all.rms_deg, r.linear.beta_all.max_deg,
              r.linear.beta_nonlinear.rms_deg,
              r.nonlinear.beta_all.rms_deg / r.linear.beta_all.rms_deg,
              r.nonlinear.share_mu_identified);
  if (check_coverage) CHECK(r.nonlinear.coverage > 0.95);
  return r;
}

void beats_linear(const ScenarioRun& r) {
  CHECK(r.nonlinear.beta_nonlinear.n > 50);  // the scenario reaches the nonlinear region
  CHECK(r.nonlinear.beta_all.rms_deg < r.linear.beta_all.rms_deg);
  CHECK(r.nonlinear.beta_nonlinear.rms_deg < r.linear.beta_nonlinear.rms_deg);
}
}  // namespace


namespace {
/// The published mu of a run against the truth, tick by tick (the rules of
/// docs/observer.md "mu: what is published").
struct MuTicks {
  std::size_t n = 0;             ///< ticks
  std::size_t n_id = 0;          ///< ticks with MuIdentified
  std::size_t n_id_within = 0;   ///< of those, |RoadFriction - mu| <= 0.1
  std::size_t n_covered = 0;     ///< ticks with |RoadFriction - mu| <= 2 MuUncertainty
  double max_over_id = -1e9;     ///< largest RoadFriction - mu while identified
  double max_lb_over = -1e9;     ///< largest MuLowerBound - mu
  double max_over_fallback = -1e9;  ///< largest RoadFriction - max(default, bound) while not identified
  double first_id_s = -1.0;      ///< first MuIdentified tick, s from the first tick
  double max_beta_err_deg = 0.0; ///< over BetaValid ticks from t_from_s
  double min_lb_ratio_t_s = -1.0;  ///< where, s
  double min_lb_ratio = 1e9;     ///< smallest MuLowerBound / (truth's peak axle |F|/F_z of the last 2 s), where that peak >= 0.2
};

[[maybe_unused]] MuTicks mu_ticks(const ScenarioRun& r, double mu_default, double beta_from_s = 0.0) {
  MuTicks m;
  if (r.replay.ticks.empty()) return m;
  const std::uint64_t t0 = r.replay.ticks.front().time_us;
  std::deque<std::pair<double, double>> win;  // (t, larger axle |F| / F_z) of the truth, last 2 s
  std::deque<std::pair<double, double>> pending;  // the last 0.1 s, not yet in win
  for (const auto& tk : r.replay.ticks) {
    const auto& o = tk.report.outputs;
    const double ts = double(tk.time_us - betamu::sim::kEpochUs) * 1e-6;
    const double tr = double(tk.time_us - t0) * 1e-6;
    const auto& row = r.sim.truth[betamu::accuracy::truth_row_at(r, ts)];
    const double e = double(o.mu) - row.mu;
    ++m.n;
    {
      double u = 0.0;
      for (int a = 0; a < 2; ++a) {
        const double fx = row.fx[2 * a] + row.fx[2 * a + 1], fy = row.fy[2 * a] + row.fy[2 * a + 1];
        const double fz = row.fz[2 * a] + row.fz[2 * a + 1];
        if (fz > 1.0) u = std::fmax(u, std::sqrt(fx * fx + fy * fy) / fz);
      }
      // The window [t - 2 s, t - 0.1 s]: the estimator's inputs are one period
      // old and its 5 Hz low-pass needs 0.06 s to reach 0.85 of a step, so a
      // force shown less than 0.1 s ago is not yet demonstrated.
      pending.emplace_back(ts, u);
      while (!pending.empty() && pending.front().first <= ts - 0.1) {
        const auto x = pending.front();
        pending.pop_front();
        while (!win.empty() && win.back().second <= x.second) win.pop_back();
        win.push_back(x);
      }
      while (!win.empty() && win.front().first < ts - 2.0) win.pop_front();
      const double peak = win.empty() ? 0.0 : win.front().second;
      if (peak >= 0.2 && o.status.flags.lower_bound_valid &&
          double(o.mu_lower_bound) / peak < m.min_lb_ratio) {
        m.min_lb_ratio = double(o.mu_lower_bound) / peak;
        m.min_lb_ratio_t_s = ts;
      }
    }
    if (std::fabs(e) <= 2.0 * double(o.mu_uncertainty)) ++m.n_covered;
    m.max_lb_over = std::fmax(m.max_lb_over, double(o.mu_lower_bound) - row.mu);
    if (o.status.flags.mu_identified) {
      ++m.n_id;
      if (std::fabs(e) <= 0.1) ++m.n_id_within;
      m.max_over_id = std::fmax(m.max_over_id, e);
      if (m.first_id_s < 0.0) m.first_id_s = tr;
    } else {
      m.max_over_fallback = std::fmax(m.max_over_fallback,
                                      double(o.mu) - std::fmax(mu_default, double(o.mu_lower_bound)));
    }
    if (o.status.flags.beta_valid && tr >= beta_from_s) {
      m.max_beta_err_deg = std::fmax(m.max_beta_err_deg, std::fabs(double(o.beta_rad) - row.beta) * 57.29578);
    }
  }
  std::printf("\n    mu: identified %.2f (within 0.1: %.2f), max over while identified %+.3f, bound max over "
              "%+.3f, 2 sigma coverage %.3f, bound / peak used of 2 s >= %.3f (at %.2f s)",
              double(m.n_id) / double(m.n), m.n_id ? double(m.n_id_within) / double(m.n_id) : 1.0,
              m.n_id ? m.max_over_id : 0.0, m.max_lb_over, double(m.n_covered) / double(m.n), m.min_lb_ratio, m.min_lb_ratio_t_s);
  return m;
}
}  // namespace
