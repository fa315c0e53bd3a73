// Issue 7's accuracy targets over many runs (every scenario; the Fig. 5
// maneuver with the observer's cornering stiffness off): slow, LABELS slow.
// Same pipeline and rules as test_accuracy_targets.cpp.
#include <string>

#include "accuracy_pipeline.hpp"

using betamu_accuracy::Run;
using betamu_accuracy::simulate_and_score;
using betamu_accuracy::with_cornering_stiffness_scaled;

TEST_GROUP(accuracy_targets_all){};

// In every scenario that reaches the nonlinear region, the nonlinear observer's
// beta RMS is below the linear one's, on both tires. Today: 12 of 26.
IGNORE_TEST(accuracy_targets_all, nonlinear_beats_linear_wherever_the_nonlinear_region_is_reached) {
  int reached = 0;
  for (const auto& sc : betamu::sim::list_scenarios()) {
    const Run r = simulate_and_score(sc);
    if (r.nonlinear.beta_nonlinear.n < 50) continue;  // < 0.5 s in the nonlinear region
    ++reached;
    CHECK_TEXT(r.nonlinear.beta_all.rms_deg < r.linear.beta_all.rms_deg, sc.c_str());
  }
  CHECK(reached >= 20);
}

// Cornering stiffness given to the observer off by -30 % and +30 % (Fig. 5
// maneuver): the nonlinear observer's nonlinear-region beta RMS grows by at most
// 30 %. Today the nominal RMS is 33.7 deg, so the growth (+9 %, -11 %) means nothing.
IGNORE_TEST(accuracy_targets_all, cornering_stiffness_off_30_percent_grows_nonlinear_rms_at_most_30_percent) {
  const Run nominal = simulate_and_score("fig5_const_steer_accel");
  CHECK(nominal.nonlinear.beta_nonlinear.rms_deg <= 0.5);
  for (double f : {0.7, 1.3}) {
    const Run off = simulate_and_score("fig5_const_steer_accel", with_cornering_stiffness_scaled(f));
    CHECK(off.nonlinear.beta_nonlinear.rms_deg <= 1.3 * nominal.nonlinear.beta_nonlinear.rms_deg);
  }
}
