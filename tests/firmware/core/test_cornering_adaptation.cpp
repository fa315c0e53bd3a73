// Tests of the cornering-stiffness adaptation (firmware/core,
// cornering_adaptation.hpp) against the independent test vehicle
// (test_vehicle.hpp: double precision, arctan tires, exact slip angles).
#include <cmath>
#include <cstdio>

#include "betamu/core/cornering_adaptation.hpp"
#include "betamu/core/estimator.hpp"
#include "betamu/core/tire.hpp"
#include "betamu/params.hpp"
#include "test_vehicle.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu;
using namespace betamu::core;
using testveh::kDeg;

namespace {
struct Run {
  double scale = 0.0;
  double beta_err_deg = 0.0;  ///< |beta error| at the end
};

/// A steady corner at ay (m/s^2), 20 m/s, mu 0.9, on a vehicle whose tires
/// are `truth_scale` times stiffer than the vehicle file says; T seconds.
Run corner(double truth_scale, double ay, bool adapt, double T = 12.0, bool mu_lateral = true) {
  Params p = testveh::params();
  p.observer.cornering_adaptation = adapt;
  p.observer.mu_lateral = mu_lateral;
  p.tire.mu_default = 0.9f / kArctanPeakRatio;  // model mu 0.9, the truth's
  const double d = testveh::steady_corner_delta(p, 0.9, 20.0, ay, truth_scale);
  testveh::Vehicle car(p, 0.9);
  car.cf *= truth_scale;
  car.cr *= truth_scale;
  car.vx = 20.0;
  car.delta = d;
  car.settle(6.0);
  Estimator est;
  est.init(p);
  std::uint64_t t = 0;
  Run r;
  testveh::drive(car, est, t, int(T / 0.01 + 0.5), [&](int, testveh::Vehicle& c, const EstimatorOutputs& out) {
    r.scale = out.cornering_scale;
    r.beta_err_deg = std::fabs(double(out.beta_rad) - c.beta()) * kDeg;
  });
  return r;
}
}  // namespace

TEST_GROUP(cornering_adaptation){};

// In a steady corner at 0.3 g the scale converges to the truth's ratio
// (the test vehicle's tires are of the model's family), and beta with it.
TEST(cornering_adaptation, identifies_the_stiffness_scale_and_removes_the_beta_error) {
  for (double f : {0.7, 1.0, 1.3}) {
    const Run on = corner(f, 3.0, true);
    const Run off = corner(f, 3.0, false);
    std::printf("\n  truth C x%.1f: scale %.4f, beta error %.4f deg (without adaptation %.4f deg)", f,
                on.scale, on.beta_err_deg, off.beta_err_deg);
    DOUBLES_EQUAL(f, on.scale, 0.005 * f);
    CHECK(on.beta_err_deg < 0.01);
    if (f != 1.0) CHECK(off.beta_err_deg > 0.1);  // the case is one the adaptation has to fix
  }
  // It does not depend on the lateral mu information being on.
  DOUBLES_EQUAL(1.3, corner(1.3, 3.0, true, 12.0, false).scale, 0.005 * 1.3);
}

// No information, no change: driving straight, or cornering beyond the
// linear-range window (0.8 mu g), or the linear baseline model.
TEST(cornering_adaptation, holds_the_configured_stiffness_without_information) {
  DOUBLES_EQUAL(1.0, corner(1.3, 0.0, true, 5.0).scale, 0.0);
  DOUBLES_EQUAL(1.0, corner(1.3, 0.8 * 0.9 * 9.80665, true, 5.0).scale, 0.0);
  CorneringAdaptation ca;
  Params p = testveh::params();
  p.observer.model = ObserverModel::Linear;
  ca.init(p, 0.01f);
  LateralMuInput in;
  in.valid = true;
  in.speed_mps = 20.0f;
  in.yaw_rate_radps = 0.15f;
  in.lat_accel_mps2 = 3.0f;
  in.delta_rad = 0.0f;
  for (int i = 0; i < 4; ++i) in.fz_n[i] = 3400.0f;
  for (int k = 0; k < 1000; ++k) CHECK_FALSE(ca.step(in, 0.9f));
  DOUBLES_EQUAL(1.0, ca.scale(), 0.0);
  p.observer.model = ObserverModel::Nonlinear;
  ca.init(p, 0.01f);
  for (int k = 0; k < 1000; ++k) CHECK_TRUE(ca.step(in, 0.9f));  // the same data inform the nonlinear model
  CHECK(ca.information() > 0.0f);
}
