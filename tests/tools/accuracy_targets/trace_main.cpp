// accuracy-trace SCENARIO [--speed-slip-tau S] [--every N] [--tick-shift-us US]:
// the estimator's internals against the truth, one row per N ticks (default
// 10, 0.1 s; a debugging aid for the core).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

#include "betamu/config/loader.hpp"
#include "betamu/version/version.hpp"
#include "betamu/sim/scenario.hpp"
#include "scenario_run.hpp"

int main(int argc, char** argv) {
  std::string scenario;
  double slip_tau_s = -1.0;  // < 0: the default vehicle's observer.speed_slip_tau
  std::size_t every = 10;
  long shift = 0;
  CLI::App app{"accuracy-trace: the estimator's internals against the simulator's truth on the\n"
               "default vehicle, one row per --every ticks (a debugging aid for the core)."};
  bool list = false;
  app.add_flag("--list", list, "print the scenario names and exit");
  app.add_option("SCENARIO", scenario, "scenario name (config/scenarios/NAME.toml, see --list) or path");
  app.add_option("--speed-slip-tau", slip_tau_s, "observer.speed_slip_tau, s (default: the vehicle file's)")
      ->check(CLI::Range(0.0, 100.0));
  app.add_option("--every", every, "a row every N ticks (default 10)")->check(CLI::Range(1, 1000000));
  app.add_option("--tick-shift-us", shift, "the tick phase, us (default 0)")->check(CLI::Range(-1000000, 1000000));
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "accuracy-trace")) return *rc;
  if (list) {
    for (const std::string& name : betamu::sim::list_scenarios()) std::printf("%s\n", name.c_str());
    return 0;
  }
  if (scenario.empty()) {
    std::fprintf(stderr, "accuracy-trace: SCENARIO is required (see --list)\nrun accuracy-trace --help for usage\n");
    return betamu::version::kExitBadArguments;
  }
  betamu::Params p;
  std::string err;
  if (!betamu::accuracy::default_vehicle(p, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  if (slip_tau_s >= 0.0) p.observer.speed_slip_tau_s = static_cast<float>(slip_tau_s);
  betamu::accuracy::ScenarioRun r;
  if (!betamu::accuracy::run_scenario(scenario, p, r, err, shift)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  std::printf("beta rms %.3f max %.3f (nl %.3f) | linear rms %.3f max %.3f (nl %.3f)\n",
              r.nonlinear.beta_all.rms_deg, r.nonlinear.beta_all.max_deg,
              r.nonlinear.beta_nonlinear.rms_deg, r.linear.beta_all.rms_deg,
              r.linear.beta_all.max_deg, r.linear.beta_nonlinear.rms_deg);
  std::printf("   t   beta_t  beta_e  beta_l  mu_t  mu  mu_lon mu_lat sig  bound id sat lon lat  ay_t   ax_t  af_e  ar_e  af_t  ar_t  cf     cr   slip_t0 slip_t2  v_t  v_e  vw_fr rho_fr slip_e_fr slipping rho_t_fr slip_t_fr ax_off c_scale mu_model mu_sig LYH\n");
  const std::uint64_t t0 = r.replay.ticks.empty() ? 0 : r.replay.ticks.front().time_us;
  for (std::size_t k = 0; k < r.replay.ticks.size(); k += every) {
    const auto& tk = r.replay.ticks[k];
    const auto& o = tk.report.outputs;
    const double ts = double(tk.time_us - t0) * 1e-6;
    const auto& tr = r.sim.truth[betamu::accuracy::truth_row_at(r, ts)];
    const double d = 57.29578;
    std::printf("%5.2f %7.3f %7.3f %7.3f %5.2f %5.2f %5.2f %5.2f %5.2f %5.2f %d %d %d %d %6.2f %6.2f %6.2f %6.2f %6.2f %6.2f %6.0f %6.0f %6.3f %6.3f %7.3f %7.3f %7.3f %6.3f %7.4f %d %6.3f %7.4f %7.4f %6.3f %5.2f %5.3f %d%d%d\n",
                ts, tr.beta * d, o.beta_rad * d, tk.report.beta_linear_rad * d, tr.mu, o.mu,
                o.mu_longitudinal, o.mu_lateral, o.mu_lateral_sigma, o.mu_lower_bound,
                o.status.flags.mu_identified, o.status.flags.tire_saturation, o.mu_longitudinal_active, o.mu_lateral_active,
                tr.lat_accel, tr.long_accel, o.alpha_front_rad * d, o.alpha_rear_rad * d,
                tr.alpha_f * d, tr.alpha_r * d, o.cp_front_n_per_rad, o.cp_rear_n_per_rad,
                tr.slip[0], tr.slip[2], tr.vx, o.speed_mps, tk.report.inputs.wheel_speed_radps[1] * p.wheel.radius_m, o.fx_n[1] / o.fz_n[1], (tk.report.inputs.wheel_speed_radps[1] * p.wheel.radius_m - o.speed_mps) / o.speed_mps, o.wheels_slipping, tr.fx[1] / tr.fz[1], tr.slip[1], o.long_accel_offset_mps2, o.cornering_scale, o.mu_model, o.mu_uncertainty, o.status.flags.mu_from_longitudinal, o.status.flags.mu_from_lateral, o.status.flags.mu_held);
  }
  return 0;
}
