// Helpers of the accuracy-target tests.
#pragma once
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

