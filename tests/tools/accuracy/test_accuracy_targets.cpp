// Issue 7's accuracy targets, asserted on the simulator's scenarios: each
// scenario is simulated (betamu-sim's library, seed 1, default vehicle), its
// frames go through the firmware's own control task on the virtual clock
// (betamu-replay's library) and the metrics are betamu-eval's (tools/accuracy).
// The same pipeline as tools/eval, in process.
//
// Targets that today's observer misses are IGNORE_TEST with the measured
// numbers beside them (docs/results.md has them all); each becomes TEST when
// the observer meets it. Never weaken a bound to make it pass.
#include <string>

#include "accuracy_pipeline.hpp"

using betamu_accuracy::Run;
using betamu_accuracy::simulate_and_score;

TEST_GROUP(accuracy_targets){};

// Lane change at 80 km/h on mu 1.0 (peak a_y about 7 m/s^2): beta RMS <= 0.3 deg, max <= 1.0 deg.
TEST(accuracy_targets, lane_change_80kmh_beta_rms_0_3_max_1_0_deg) {
  const Run r = simulate_and_score("fig4_lane_change");
  CHECK(r.nonlinear.coverage > 0.99);
  CHECK(r.nonlinear.beta_all.rms_deg <= 0.3);
  CHECK(r.nonlinear.beta_all.max_deg <= 1.0);
  CHECK(r.nonlinear.beta_all.rms_deg < r.linear.beta_all.rms_deg);
}

// Sine with dwell at 80 km/h (beta of several degrees): beta RMS <= 1.0 deg, max <= 2.5 deg.
TEST(accuracy_targets, sine_with_dwell_80kmh_beta_rms_1_0_max_2_5_deg) {
  const Run r = simulate_and_score("sine_dwell_80kmh");
  CHECK(r.nonlinear.beta_all.rms_deg <= 1.0);
  CHECK(r.nonlinear.beta_all.max_deg <= 2.5);
  CHECK(r.nonlinear.beta_all.rms_deg < r.linear.beta_all.rms_deg);
}

// Constant 3 deg steer accelerating to the limit on mu 1.0: beta RMS <= 0.5 deg.
// Met: 0.25 deg (linear 0.80).
TEST(accuracy_targets, const_steer_accelerating_mu_1_beta_rms_0_5_deg) {
  const Run r = simulate_and_score("fig5_const_steer_accel");
  CHECK(r.nonlinear.beta_all.rms_deg <= 0.5);
}

// The same on mu 0.5 after a traction phase: mu identified, beta RMS <= 0.7 deg.
// Today: 13.4 deg, mu within 0.1 only from 19.2 s.
IGNORE_TEST(accuracy_targets, const_steer_accelerating_mu_0_5_mu_identified_beta_rms_0_7_deg) {
  const Run r = simulate_and_score("fig5_const_steer_accel_mu05");
  CHECK(r.nonlinear.time_to_identify_after_excitation_s >= 0.0);
  CHECK(r.nonlinear.time_to_identify_after_excitation_s <= 1.5);
  CHECK(r.nonlinear.beta_all.rms_deg <= 0.7);
}

// mu within 0.1 of the truth within 1.5 s of the start of a traction phase using
// >= 50 % of the friction, on mu 0.3, 0.5 and 0.8. (On 0.8 the default 0.9 is
// already within 0.1.) Today: 0.3 and 0.5 never within 0.1 (errors 0.60, 0.36).
IGNORE_TEST(accuracy_targets, mu_within_0_1_within_1_5_s_of_traction_on_0_3_0_5_0_8) {
  for (const char* sc : {"mu_traction_03", "mu_traction_05", "mu_traction_08"}) {
    const Run r = simulate_and_score(sc);
    DOUBLES_EQUAL_TEXT(2.0, r.nonlinear.excitation_start_s, 0.05, sc);
    CHECK_TEXT(r.nonlinear.time_to_identify_after_excitation_s >= 0.0, sc);
    CHECK_TEXT(r.nonlinear.time_to_identify_after_excitation_s <= 1.5, sc);
  }
}

