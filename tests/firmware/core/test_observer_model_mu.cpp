// Tests of the observer's model mu below the peak (ObserverModelMu,
// observer.hpp; docs/observer.md "The model mu below the peak"): off by
// default, the first-order following of an accepted axle-force solution
// against its closed form, and every refusal rule.
#include <cmath>

#include "betamu/core/observer.hpp"
#include "betamu/core/tire.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu;
using namespace betamu::core;

namespace {
constexpr float kDt = 0.01f;

/// A solution below the peak in a quasi-steady corner: informative (sigma
/// under half the gate), both secants well above 1/3.
LateralMuResult below_peak_solution(float mu) {
  LateralMuResult r;
  r.mu = mu;
  r.sigma_mu = 0.1f;
  r.alpha_rear_rad = -0.03f;
  r.fits = true;
  r.current_fits = true;
  r.valid = true;
  r.secant_front = 0.7f;
  r.secant_rear = 0.75f;
  return r;
}

Params enabled() {
  Params p = default_params();
  p.observer.below_peak_mu = true;
  return p;
}
}  // namespace

TEST_GROUP(observer_model_mu){};

TEST(observer_model_mu, off_by_default_it_is_the_identifications_mu) {
  const Params p = default_params();
  CHECK_FALSE(p.observer.below_peak_mu);
  ObserverModelMu m;
  m.init(p, kDt);
  const LateralMuResult lat = below_peak_solution(0.6f);
  for (int i = 0; i < 500; ++i) {
    const float mu_e = 1.0f + 0.001f * static_cast<float>(i % 7);
    const float out = m.step(mu_e, 0.3f, false, lat, 4.0f, true, 1.0f, 0.0f);
    CHECK_EQUAL(mu_e, out);  // bit-exact: the switch off changes nothing
    CHECK_FALSE(m.following());
  }
}

TEST(observer_model_mu, follows_an_accepted_solution_with_its_time_constant) {
  ObserverModelMu m;
  const Params p = enabled();
  m.init(p, kDt);
  const float mu_e = 1.07f, mu_lat = 0.70f;
  const LateralMuResult lat = below_peak_solution(mu_lat);
  // Weight 1 (sigma 0.1 under half the gate 0.5, quasi-steady, structure 1):
  // x_n = mu_lat + (mu_e - mu_lat) (1 - dt / tau)^n with tau = 1 s.
  for (int n = 1; n <= 500; ++n) {
    const float out = m.step(mu_e, 0.4f, false, lat, 4.2f, true, 1.0f, 0.0f);
    CHECK_TRUE(m.following());
    const double expect = mu_lat + (mu_e - mu_lat) * std::pow(1.0 - double(kDt) / 1.0, n);
    DOUBLES_EQUAL(expect, out, 1.0e-4);
  }
  DOUBLES_EQUAL(mu_lat, m.mu(), 0.01);  // 5 s: within e^-5 of the step
}

TEST(observer_model_mu, refuses_the_saturated_branch_transients_a_doubted_structure_and_evidence) {
  const float mu_e = 1.07f;
  struct Case {
    const char* what;
    LateralMuResult lat;
    float ay, structure, yaw_accel;
    bool evidence;
  };
  LateralMuResult sat = below_peak_solution(0.45f);
  sat.secant_rear = 0.2f;  // past the brush law's sliding point: the saturated branch
  LateralMuResult noisy = below_peak_solution(0.6f);
  noisy.sigma_mu = 0.6f;  // above the identification's gate
  noisy.valid = false;
  const Case cases[] = {
      {"saturated branch", sat, 4.0f, 1.0f, 0.0f, false},
      {"uninformative", noisy, 4.0f, 1.0f, 0.0f, false},
      {"transient", below_peak_solution(0.6f), 4.0f, 1.0f, 0.2f, false},
      {"straight", below_peak_solution(0.6f), 0.5f, 1.0f, 0.0f, false},
      {"structure contradicted", below_peak_solution(0.6f), 4.0f, 0.0f, 0.0f, false},
      {"peak evidence", below_peak_solution(0.6f), 4.0f, 1.0f, 0.0f, true},
  };
  for (const Case& c : cases) {
    ObserverModelMu m;
    const Params p = enabled();
    m.init(p, kDt);
    for (int i = 0; i < 300; ++i) {
      const float out = m.step(mu_e, 0.4f, c.evidence, c.lat, c.ay, true, c.structure, c.yaw_accel);
      if (out != mu_e) {
        FAIL(c.what);
      }
    }
  }
}

TEST(observer_model_mu, holds_like_an_identified_mu_then_returns_and_respects_the_bound) {
  Params p = enabled();
  ObserverModelMu m;
  m.init(p, kDt);
  const float mu_e = 1.07f;
  for (int i = 0; i < 1000; ++i) m.step(mu_e, 0.4f, false, below_peak_solution(0.7f), 4.2f, true, 1.0f, 0.0f);
  const float held = m.mu();
  DOUBLES_EQUAL(0.70f, held, 1.0e-3f);
  const LateralMuResult none{};  // the solution did not run (straight)
  const int hold_n = static_cast<int>(p.observer.mu_hold_s / kDt);
  for (int i = 0; i < hold_n - 10; ++i) m.step(mu_e, 0.0f, false, none, 0.0f, true, 1.0f, 0.0f);
  DOUBLES_EQUAL(held, m.mu(), 1.0e-6f);
  // 2 s past the hold: back towards the identification's value at mu_return_rate.
  for (int i = 0; i < 210; ++i) m.step(mu_e, 0.0f, false, none, 0.0f, true, 1.0f, 0.0f);
  DOUBLES_EQUAL(held + 2.0f * p.observer.mu_return_rate_per_s, m.mu(), 0.01f);
  // Never below the utilised-friction bound.
  const float out = m.step(mu_e, 0.95f, false, none, 0.0f, true, 1.0f, 0.0f);
  DOUBLES_EQUAL(0.95f, out, 1.0e-6f);
}

TEST(observer_model_mu, raises_at_the_identifications_rate_even_in_a_transient) {
  Params p = enabled();
  ObserverModelMu m;
  m.init(p, kDt);
  const float mu_e = 1.07f;
  for (int i = 0; i < 1000; ++i) m.step(mu_e, 0.2f, false, below_peak_solution(0.6f), 4.2f, true, 1.0f, 0.0f);
  DOUBLES_EQUAL(0.6f, m.mu(), 1.0e-3f);
  // A grippier road in a slalom (yaw acceleration above the quasi-steady
  // taper): k = mu_lateral_gain dt per period towards the higher solution.
  const float k = p.observer.mu_lateral_gain_per_s * kDt;
  double expect = m.mu();
  for (int n = 0; n < 30; ++n) {
    const float out = m.step(mu_e, 0.2f, false, below_peak_solution(1.3f), 6.0f, true, 1.0f, 0.3f);
    expect += k * (1.3 - expect);
    DOUBLES_EQUAL(expect, out, 1.0e-4);
  }
  CHECK(m.mu() > 1.25f);
}
