// Issue 7's accuracy targets: shipped simulator scenarios (seed 1, default
// vehicle file, brush-like truth tire) run through the firmware's own control
// task, measured with betamu_eval (tools/accuracy). Numbers in degrees.
#include <cstdio>
#include <string>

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

TEST(accuracy_targets, const_steer_accelerating_mu05_with_traction_phase) {
  const ScenarioRun r = run_named("fig5_const_steer_accel_mu05");
  CHECK(r.nonlinear.share_mu_identified > 0.5);
  CHECK(r.nonlinear.beta_all.rms_deg <= 0.7);
  beats_linear(r);
}

