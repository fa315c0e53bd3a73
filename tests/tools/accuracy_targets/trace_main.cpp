// accuracy-trace SCENARIO: the estimator's internals against the truth, one
// row per 0.1 s (a debugging aid for the core). Environment: SLIPTAU (the
// observer.speed_slip_tau), TRACE_EVERY (rows every N ticks), TICK_SHIFT_US
// (the tick phase).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "betamu/config/loader.hpp"
#include "scenario_run.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: accuracy-trace SCENARIO\n");
    return 2;
  }
  betamu::Params p;
  std::string err;
  if (!betamu::accuracy::default_vehicle(p, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  if (std::getenv("SLIPTAU")) p.observer.speed_slip_tau_s = float(std::atof(std::getenv("SLIPTAU")));
  betamu::accuracy::ScenarioRun r;
  const long shift = std::getenv("TICK_SHIFT_US") ? std::atol(std::getenv("TICK_SHIFT_US")) : 0;
  if (!betamu::accuracy::run_scenario(argv[1], p, r, err, shift)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  std::printf("beta rms %.3f max %.3f (nl %.3f) | linear rms %.3f max %.3f (nl %.3f)\n",
              r.nonlinear.beta_all.rms_deg, r.nonlinear.beta_all.max_deg,
              r.nonlinear.beta_nonlinear.rms_deg, r.linear.beta_all.rms_deg,
              r.linear.beta_all.max_deg, r.linear.beta_nonlinear.rms_deg);
  std::printf("   t   beta_t  beta_e  beta_l  mu_t  mu  mu_lon mu_lat sig  bound id sat lon lat  ay_t   ax_t  af_e  ar_e  af_t  ar_t  cf     cr   slip_t0 slip_t2  v_t  v_e  vw_fr rho_fr slip_e_fr slipping rho_t_fr slip_t_fr ax_off c_scale mu_model mu_sig LYH\n");
  const std::uint64_t t0 = r.replay.ticks.empty() ? 0 : r.replay.ticks.front().time_us;
  for (std::size_t k = 0; k < r.replay.ticks.size(); k += (std::getenv("TRACE_EVERY") ? std::size_t(std::atoi(std::getenv("TRACE_EVERY"))) : 10u)) {
    const auto& tk = r.replay.ticks[k];
    const auto& o = tk.report.outputs;
    const double ts = double(tk.time_us - t0) * 1e-6;
    const auto& tr = r.sim.truth[betamu::accuracy::truth_row_at(r, ts)];
    const double d = 57.29578;
    std::printf("%5.2f %7.3f %7.3f %7.3f %5.2f %5.2f %5.2f %5.2f %5.2f %5.2f %d %d %d %d %6.2f %6.2f %6.2f %6.2f %6.2f %6.2f %6.0f %6.0f %6.3f %6.3f %7.3f %7.3f %7.3f %6.3f %7.4f %d %6.3f %7.4f %7.4f %6.3f %5.2f %5.3f %d%d%d\n",
                ts, tr.beta * d, o.beta_rad * d, tk.report.beta_linear_rad * d, tr.mu, o.mu,
                o.mu_longitudinal, o.mu_lateral, o.mu_lateral_sigma, o.mu_lower_bound,
                o.mu_identified, o.tire_saturation, o.mu_longitudinal_active, o.mu_lateral_active,
                tr.lat_accel, tr.long_accel, o.alpha_front_rad * d, o.alpha_rear_rad * d,
                tr.alpha_f * d, tr.alpha_r * d, o.cp_front_n_per_rad, o.cp_rear_n_per_rad,
                tr.slip[0], tr.slip[2], tr.vx, o.speed_mps, tk.report.inputs.wheel_speed_radps[1] * p.wheel.radius_m, o.fx_n[1] / o.fz_n[1], (tk.report.inputs.wheel_speed_radps[1] * p.wheel.radius_m - o.speed_mps) / o.speed_mps, o.wheels_slipping, tr.fx[1] / tr.fz[1], tr.slip[1], o.long_accel_offset_mps2, o.cornering_scale, o.mu_model, o.mu_uncertainty, o.mu_from_longitudinal, o.mu_from_lateral, o.mu_held);
  }
  return 0;
}
