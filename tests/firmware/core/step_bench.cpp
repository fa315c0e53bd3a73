// core-step-bench [paper|decoupled|linear|traction] [N]: N estimation steps in
// a steady 4 m/s^2 corner with traction (or, "traction", straight-line
// traction at 2.8 m/s^2 with 2 % slip and rho ~0.3, where the longitudinal mu
// identification runs on every wheel), for callgrind instruction counts of
// Estimator::step (docs/observer.md). Not a test; deterministic.
#include <cmath>
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "betamu/core/estimator.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/version/version.hpp"

int main(int argc, char** argv) {
  std::string which = "decoupled";
  int n = 1000;
  CLI::App app{"core-step-bench: N estimation steps of Estimator::step in a steady 4 m/s^2 corner\n"
               "with traction (or, \"traction\", straight-line traction at 2.8 m/s^2 with 2 % slip),\n"
               "for callgrind instruction counts (docs/observer.md). Deterministic; not a test."};
  app.add_option("VARIANT", which, "paper, decoupled (default), linear or traction")
      ->check(CLI::IsMember({"paper", "decoupled", "linear", "traction"}));
  app.add_option("N", n, "steps (default 1000)")->check(CLI::Range(1, 100000000));
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "core-step-bench")) return *rc;
  betamu::Params p = betamu::default_params();
  if (which == "paper") p.observer.gain = betamu::GainStructure::Paper;
  if (which == "linear") p.observer.model = betamu::ObserverModel::Linear;
  const bool traction = which == "traction";
  const float fz_n = p.vehicle.mass_kg * 9.81f / 4.0f;
  const float i_traction_a = 0.3f * fz_n * p.wheel.radius_m / p.wheel.motor_torque_constant_nm_per_a;
  static betamu::core::Estimator est;
  est.init(p);
  betamu::core::EstimatorOutputs out;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    betamu::core::EstimatorInputs in;
    in.time_us = 10000ull * static_cast<unsigned>(k + 1);
    in.road_wheel_angle_rad = 0.03f + 0.001f * std::sin(0.01f * static_cast<float>(k));
    in.yaw_rate_radps = 0.2f;
    in.lat_accel_mps2 = 4.0f;
    in.long_accel_mps2 = 1.0f;
    for (int i = 0; i < 4; ++i) {
      in.wheel_speed_radps[i] = 20.0f / 0.28f * (1.0f + 0.002f * static_cast<float>(i));
      in.motor_current_a[i] = 60.0f;
      in.wheel_speed_valid[i] = in.motor_current_valid[i] = true;
    }
    in.yaw_rate_valid = in.lat_accel_valid = in.long_accel_valid = in.steering_valid = true;
    if (traction) {
      const float v_mps = 10.0f + 2.8f * 0.01f * static_cast<float>(k);
      in.road_wheel_angle_rad = 0.0f;
      in.yaw_rate_radps = 0.0f;
      in.lat_accel_mps2 = 0.0f;
      in.long_accel_mps2 = 2.8f;
      const bool driving = k >= 50;  // rolling freely first: the speed starts right
      for (int i = 0; i < 4; ++i) {
        in.wheel_speed_radps[i] = v_mps * (driving ? 1.02f : 1.0f) / p.wheel.radius_m;
        in.motor_current_a[i] = driving ? i_traction_a : 0.0f;
      }
    }
    est.step(in, out);
    sum += static_cast<double>(out.beta_rad);
  }
  std::printf("%s: %d steps, mean beta %.6f rad, mu %.3f, longitudinal id %d\n", which.c_str(), n, sum / n,
              static_cast<double>(out.mu), out.mu_longitudinal_active ? 1 : 0);
  return 0;
}
