// The accuracy targets (docs/results.md): shipped simulator scenarios (seed 1, default
// vehicle file, brush-like truth tire) run through the firmware's own control
// task, measured with betamu_eval (tools/accuracy). Numbers in degrees.
#include <cmath>
#include <cstdio>
#include <string>

#include "betamu/core/tire.hpp"
#include "target_helpers.hpp"

#include <CppUTest/TestHarness.h>



TEST_GROUP(accuracy_targets){};

TEST(accuracy_targets, lane_change_80kmh_mu1) {
  const ScenarioRun r = run_named("fig4_lane_change");
  CHECK(r.nonlinear.beta_all.rms_deg <= 0.3);
  CHECK(r.nonlinear.beta_all.max_deg <= 1.0);
  beats_linear(r);
}

TEST(accuracy_targets, sine_with_dwell_80kmh) {
  const ScenarioRun r = run_named("sine_dwell_80kmh");
  CHECK(r.nonlinear.beta_all.rms_deg <= 1.0);
  CHECK(r.nonlinear.beta_all.max_deg <= 2.5);
  beats_linear(r);
}

// Constant steer accelerating on mu 0.5 after a traction phase: "mu
// identified, beta RMS <= 0.7 deg". The traction phase uses 58 % of the
// friction: no peak evidence, so it identifies the model's mu (the observer
// uses it) but not RoadFriction; the corner that follows reaches the front
// axle's peak and identifies it from the lateral data.
TEST(accuracy_targets, const_steer_accelerating_mu05_with_traction_phase) {
  const ScenarioRun r = run_named("fig5_const_steer_accel_mu05");
  const MuTicks m = mu_ticks(r, 0.9);
  CHECK(r.nonlinear.beta_all.rms_deg <= 0.7);
  beats_linear(r);
  // Whenever MuIdentified: within 0.1 on >= 90 % of those ticks, never more
  // than 0.15 above the road.
  if (m.n_id > 0) {
    CHECK(double(m.n_id_within) >= 0.9 * double(m.n_id));
    CHECK(m.max_over_id <= 0.15);
  }
  CHECK(m.max_lb_over <= 0.05);
  CHECK(m.max_over_fallback <= 1e-6);
}

// Straight traction using about 58 % of the friction on mu 0.3 / 0.5 / 0.8
// (a_x >= 0.5 mu g for 3 s from t = 2 s): below the slip peak, so no
// evidence that pins the peak (docs/observer.md, the q table: the peak is not
// identifiable to 0.1 from below it for an unknown tire shape).
// MuIdentified stays 0 and RoadFriction is the default raised to the bound;
// the model's own mu (what the observer uses, mu_model converted to a peak)
// is within 0.1 of the road 1.5 s after the start of traction.
TEST(accuracy_targets, sub_peak_traction_identifies_the_model_mu_but_not_road_friction) {
  for (const char* sc : {"mu_traction_03", "mu_traction_05", "mu_traction_08"}) {
    const ScenarioRun r = run_named(sc);
    const MuTicks m = mu_ticks(r, 0.9);
    CHECK_TEXT(m.n_id == 0, sc);
    CHECK_TEXT(m.max_over_fallback <= 1e-6, sc);
    CHECK_TEXT(m.max_lb_over <= 0.05, sc);
    betamu::Params p;
    std::string err;
    CHECK(betamu::accuracy::default_vehicle(p, err));
    double model_err = -1.0;
    for (const auto& tk : r.replay.ticks) {
      const double ts = double(tk.time_us - betamu::sim::kEpochUs) * 1e-6;
      if (ts >= 3.5) {
        const double mu_peak = betamu::core::tire_physical_mu(p.tire.law, tk.report.outputs.mu_model);
        model_err = std::fabs(mu_peak - r.sim.truth[betamu::accuracy::truth_row_at(r, ts)].mu);
        break;
      }
    }
    std::printf("\n    %s: model mu error at +1.5 s %.3f", sc, model_err);
    CHECK_TEXT(model_err >= 0.0 && model_err <= 0.1, sc);
  }
}

// A 0.7 g lane change on mu 1.0 is below the limit: no evidence of the peak,
// MuIdentified stays 0 and RoadFriction never exceeds max(default, bound).
TEST(accuracy_targets, sub_peak_lane_change_is_not_evidence) {
  const ScenarioRun r = run_named("fig4_lane_change");
  const MuTicks m = mu_ticks(r, 0.9);
  CHECK(m.n_id == 0);
  CHECK(m.max_over_fallback <= 1e-6);
  CHECK(m.max_lb_over <= 0.05);
}

// An ECU reset mid-drive: the log starts at 100 km/h in a steady 0.47 g
// corner (beta -2.05 deg). From 1 s after the first tick |beta error|
// <= 0.5 deg; before that BetaValid = 0 or |beta error| <= 1 deg; no
// MuIdentified (no peak evidence in the run).
TEST(accuracy_targets, start_at_speed_in_a_corner) {
  const ScenarioRun r = run_named("start_at_speed_corner");
  const MuTicks early = mu_ticks(r, 0.9, 0.0);
  const MuTicks late = mu_ticks(r, 0.9, 1.0);
  std::printf("\n    start at speed: max |beta error| from the first tick %.3f deg, from 1 s %.3f deg",
              early.max_beta_err_deg, late.max_beta_err_deg);
  CHECK(early.max_beta_err_deg <= 1.0);
  CHECK(late.max_beta_err_deg <= 0.5);
  CHECK(early.n_id == 0);
}

namespace {
// Largest |difference| of the published beta (deg) and mu of run b against
// run a, b's ticks compared with a's linearly interpolated at the same
// instant described: a tick's outputs describe its time minus the alignment
// delay D its task chose from the sender phases it measured
// (docs/control-task.md, "Input alignment"), and another tick phase is
// another D.
void phase_difference(const ScenarioRun& a, const ScenarioRun& b, double& dbeta_deg, double& dmu) {
  dbeta_deg = 0.0;
  dmu = 0.0;
  auto instant = [](const betamu::replay::ReplayTick& t) {
    return t.time_us - t.report.align_delay_us;
  };
  std::size_t j = 1;
  for (const auto& tb : b.replay.ticks) {
    const std::uint64_t ib = instant(tb);
    while (j < a.replay.ticks.size() && instant(a.replay.ticks[j]) < ib) ++j;
    if (j >= a.replay.ticks.size()) break;
    const auto& t0 = a.replay.ticks[j - 1];
    const auto& t1 = a.replay.ticks[j];
    if (instant(t0) > ib) continue;
    const double w = double(ib - instant(t0)) / double(instant(t1) - instant(t0));
    const auto& o0 = t0.report.outputs;
    const auto& o1 = t1.report.outputs;
    const auto& ob = tb.report.outputs;
    if (!o0.beta_valid || !o1.beta_valid || !ob.beta_valid) continue;
    const double beta = double(o0.beta_rad) + w * double(o1.beta_rad - o0.beta_rad);
    const double mu = double(o0.mu) + w * double(o1.mu - o0.mu);
    dbeta_deg = std::fmax(dbeta_deg, std::fabs(double(ob.beta_rad) - beta) * 57.29578);
    dmu = std::fmax(dmu, std::fabs(double(ob.mu) - mu));
  }
}
}  // namespace

// Tick phase (docs/observer.md): the published nonlinear beta must not depend on the tick phase,
// i.e. on which period a frame falls into (the live chain ticks at another
// phase than the replay). History: a 5 ms shift on fig4 once moved beta by
// 2.2 deg through mu (a saturated low-mu branch of the lateral solver found
// at one phase and not at another); after that fix 0.09 deg remained, and
// the live chain missed its 99 % criterion in about 1 of 7 runs. Since every
// input is interpolated at tick - 10 ms, the lateral solution's inputs are
// low-passed and the cornering-stiffness adaptation weighs its samples with
// tapers instead of gates: at most 0.020 deg and 0.023 in mu (fig4), 0.017
// deg and 0.035 (fig5) at these shifts; 4 ms puts the IMU frames of these
// seeds on the tick boundary (with the low-pass alone, 15 % of fig4's ticks
// there differed by more than 0.05 deg, up to 0.14 deg). mu keeps a small
// dependence through the lateral adaptation's MuIdentified decision (w >= 0.5).
TEST(accuracy_targets, beta_and_mu_independent_of_tick_phase) {
  betamu::Params p;
  std::string err;
  if (!betamu::accuracy::default_vehicle(p, err)) FAIL(err.c_str());
  for (const char* name : {"fig4_lane_change", "fig5_const_steer_accel"}) {
    ScenarioRun base;
    if (!betamu::accuracy::run_scenario(name, p, base, err)) FAIL(err.c_str());
    for (long shift_us : {4000L, 7000L}) {
      ScenarioRun r;
      if (!betamu::accuracy::run_scenario(name, p, r, err, shift_us)) FAIL(err.c_str());
      double dbeta = 0.0, dmu = 0.0;
      phase_difference(base, r, dbeta, dmu);
      std::printf("\n  %s tick phase +%ld us (D %llu us, unshifted %llu us): beta differs by at most "
                  "%.4f deg, mu by %.4f",
                  name, shift_us, static_cast<unsigned long long>(r.replay.stats.align_delay_us),
                  static_cast<unsigned long long>(base.replay.stats.align_delay_us), dbeta, dmu);
      CHECK(dbeta <= 0.03);
      CHECK(dmu <= 0.05);
    }
  }
}
