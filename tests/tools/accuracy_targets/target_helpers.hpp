// Helpers of the accuracy-target tests.
#pragma once
#include <cmath>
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
};

[[maybe_unused]] MuTicks mu_ticks(const ScenarioRun& r, double mu_default, double beta_from_s = 0.0) {
  MuTicks m;
  if (r.replay.ticks.empty()) return m;
  const std::uint64_t t0 = r.replay.ticks.front().time_us;
  for (const auto& tk : r.replay.ticks) {
    const auto& o = tk.report.outputs;
    const double ts = double(tk.time_us - betamu::sim::kEpochUs) * 1e-6;
    const double tr = double(tk.time_us - t0) * 1e-6;
    const auto& row = r.sim.truth[betamu::accuracy::truth_row_at(r, ts)];
    const double e = double(o.mu) - row.mu;
    ++m.n;
    if (std::fabs(e) <= 2.0 * double(o.mu_uncertainty)) ++m.n_covered;
    m.max_lb_over = std::fmax(m.max_lb_over, double(o.mu_lower_bound) - row.mu);
    if (o.mu_identified) {
      ++m.n_id;
      if (std::fabs(e) <= 0.1) ++m.n_id_within;
      m.max_over_id = std::fmax(m.max_over_id, e);
      if (m.first_id_s < 0.0) m.first_id_s = tr;
    } else {
      m.max_over_fallback = std::fmax(m.max_over_fallback,
                                      double(o.mu) - std::fmax(mu_default, double(o.mu_lower_bound)));
    }
    if (o.beta_valid && tr >= beta_from_s) {
      m.max_beta_err_deg = std::fmax(m.max_beta_err_deg, std::fabs(double(o.beta_rad) - row.beta) * 57.29578);
    }
  }
  std::printf("\n    mu: identified %.2f (within 0.1: %.2f), max over while identified %+.3f, bound max over "
              "%+.3f, 2 sigma coverage %.3f",
              double(m.n_id) / double(m.n), m.n_id ? double(m.n_id_within) / double(m.n_id) : 1.0,
              m.n_id ? m.max_over_id : 0.0, m.max_lb_over, double(m.n_covered) / double(m.n));
  return m;
}
}  // namespace
