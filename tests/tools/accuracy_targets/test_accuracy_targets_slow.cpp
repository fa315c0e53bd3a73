// The accuracy targets that take longer (LABELS slow): the mu 1.0
// constant-steer target, nonlinear versus linear in every scenario, and the
// observer's cornering stiffness off by -30 % and +30 %.
#include <cstdio>
#include <string>

#include "betamu/sim/scenario.hpp"
#include "target_helpers.hpp"

TEST_GROUP(accuracy_targets_slow){};

// Target RMS <= 0.5 deg on mu 1.0 (fig5_const_steer_accel). Met since the
// lateral mu solver restarts from the mu in use unless the data reject it
// (0.25 deg; before: 0.57, because a saturated low-mu branch, once found, was
// kept and held mu at mu_default 0.9). Also with the road's mu as default.
TEST(accuracy_targets_slow, const_steer_accelerating_mu1) {
  const ScenarioRun r = run_named("fig5_const_steer_accel");
  CHECK(r.nonlinear.beta_all.rms_deg <= 0.5);
  beats_linear(r);
  const ScenarioRun known = run_named("fig5_const_steer_accel", 1.0f);
  CHECK(known.nonlinear.beta_all.rms_deg <= 0.5);
}

TEST(accuracy_targets_slow, nonlinear_beats_linear_in_the_nonlinear_region) {
  const char* const names[] = {"fig8_steer90_40kmh",  "fig9_steer90_60kmh", "mu_step_dry_wet",
                               "fig7_mu_mismatch",    "fig4_lane_change_mf", "sine_dwell_80kmh_mf",
                               "fig9_steer90_60kmh_mf", "fig8_steer90_40kmh_mf"};
  for (const char* n : names) {
    const ScenarioRun r = run_named(n);
    beats_linear(r);
  }
}

// Every shipped scenario that reaches the nonlinear region (>= 0.5 s with
// |a_y| >= 0.4 mu g), both tires (the target names the brush tire; the
// magic-formula variants are held to it too): the nonlinear observer's beta
// RMS below the linear one's. Met in 26 of 26 since the cornering-stiffness
// adaptation (before: 24, fig6_cstiff_minus30 1.99 vs 0.23 deg and
// fig8_steer90_40kmh_mf 0.255 vs 0.196; now 0.11 and 0.04).
TEST(accuracy_targets_slow, nonlinear_beats_linear_wherever_the_nonlinear_region_is_reached) {
  int reached = 0;
  std::size_t n = 0, covered = 0;
  double worst_ratio = 1e9;  // MuLowerBound / the truth's peak axle |F|/F_z of [t - 2 s, t - 0.1 s]
  std::string worst_ratio_sc;
  for (const auto& sc : betamu::sim::list_scenarios()) {
    const ScenarioRun r = run_named(sc, -1.0f, false);  // fault and low-speed runs cover less
    // The published mu on every run (docs/observer.md "mu: what is
    // published"): MuLowerBound never more than 0.05 above the road;
    // RoadFriction never above the default raised to the bound unless
    // identified, and then never more than 0.15 above the road.
    const MuTicks m = mu_ticks(r, 0.9);
    CHECK_TEXT(m.max_lb_over <= 0.05, sc.c_str());
    CHECK_TEXT(m.max_over_fallback <= 1e-6, sc.c_str());
    if (m.n_id > 0) CHECK_TEXT(m.max_over_id <= 0.15, sc.c_str());
    n += m.n;
    covered += m.n_covered;
    if (m.min_lb_ratio < worst_ratio) {
      worst_ratio = m.min_lb_ratio;
      worst_ratio_sc = sc;
    }
    if (r.nonlinear.beta_nonlinear.n < 50) continue;
    ++reached;
    CHECK_TEXT(r.nonlinear.beta_all.rms_deg < r.linear.beta_all.rms_deg, sc.c_str());
  }
  CHECK(reached >= 20);
  // |RoadFriction - mu| <= 2 MuUncertainty on at least 95 % of all ticks.
  std::printf("\n  2-sigma coverage of RoadFriction over every shipped scenario: %.4f of %zu ticks\n",
              double(covered) / double(n), n);
  CHECK(double(covered) >= 0.95 * double(n));
  // Reported, not asserted (docs/observer.md "Open"): the bound against the
  // larger axle's utilisation of the last 2 s.
  std::printf("  smallest MuLowerBound / peak axle |F|/F_z of the last 2 s: %.3f (%s)\n", worst_ratio,
              worst_ratio_sc.c_str());
}

// The paper's Figure 6 claim: the nonlinear observer is insensitive to an
// error of the cornering stiffness in the nonlinear region. On Figure 5's
// maneuver with the observer's C off by -30 % and +30 % (the simulated vehicle
// unchanged), its nonlinear-region beta RMS grows by at most 30 %. Met through
// the cornering-stiffness adaptation (cornering_adaptation.hpp): the
// identified scale times the configured C converges to the same stiffness
// whatever the configured C, before the run reaches the nonlinear region, so
// the growth is 0 % (nominal 0.13 deg); without it 2.34 deg (+1318 %) and
// 0.47 (+186 %): below the peak the slip angle a tire model needs for a force
// scales with 1/C at every utilisation. The linear observer's change is
// printed beside it (-74 % / +63 %: a 30 % lower C happens to be the brush
// tire's secant stiffness at this maneuver's 64 % front utilisation).
TEST(accuracy_targets_slow, cornering_stiffness_off_30_percent_grows_nonlinear_rms_at_most_30_percent) {
  betamu::Params truth;
  std::string err;
  if (!betamu::accuracy::default_vehicle(truth, err)) FAIL(err.c_str());
  for (const char* sc : {"fig5_const_steer_accel", "fig5_const_steer_accel_mf"}) {
    ScenarioRun nominal;
    if (!betamu::accuracy::run_scenario(sc, truth, nominal, err)) FAIL(err.c_str());
    for (float f : {0.7f, 1.3f}) {
      betamu::Params obs = truth;
      obs.tire.cornering_stiffness_front_n_per_rad *= f;
      obs.tire.cornering_stiffness_rear_n_per_rad *= f;
      ScenarioRun off;
      if (!betamu::accuracy::run_scenario(sc, truth, off, err, 0, &obs)) FAIL(err.c_str());
      const double n0 = nominal.nonlinear.beta_nonlinear.rms_deg;
      const double l0 = nominal.linear.beta_nonlinear.rms_deg;
      std::printf("\n  %s C x%.1f: nonlinear-region RMS nonlinear %.3f -> %.3f deg (%+.0f %%), "
                  "linear %.3f -> %.3f deg (%+.0f %%)",
                  sc, double(f), n0, off.nonlinear.beta_nonlinear.rms_deg,
                  100.0 * (off.nonlinear.beta_nonlinear.rms_deg / n0 - 1.0), l0,
                  off.linear.beta_nonlinear.rms_deg, 100.0 * (off.linear.beta_nonlinear.rms_deg / l0 - 1.0));
      CHECK_TEXT(off.nonlinear.beta_nonlinear.rms_deg <= 1.3 * n0, sc);
    }
  }
}
