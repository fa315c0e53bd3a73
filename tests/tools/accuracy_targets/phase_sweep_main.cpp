// accuracy-phase-sweep SCENARIO [STEP_US]: how much the published outputs
// depend on the tick phase (docs/observer.md, "Tick phase"). Replays SCENARIO at tick shifts of
// STEP_US (default 250) up to 10 ms and compares each run with the unshifted
// one the way the live-chain test compares live with replay: each tick with
// the base tick nearest in time; beta agrees when within 0.05 deg or within
// the base's change over one period. Prints, per shift, the share that
// agrees, the largest beta and mu differences and when the largest occurred,
// and the first tick at which a diagnostic output left its tolerance
// (a debugging aid for the core).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "betamu/version/version.hpp"
#include "betamu/sim/scenario.hpp"
#include "scenario_run.hpp"

namespace {
struct Probe {
  const char* name;
  double tol;
  double (*get)(const betamu::core::EstimatorOutputs&);
};
const Probe kProbes[] = {
    {"mu", 0.005, [](const betamu::core::EstimatorOutputs& o) { return double(o.mu); }},
    {"mu_lon", 0.005, [](const betamu::core::EstimatorOutputs& o) { return double(o.mu_longitudinal); }},
    {"mu_lat", 0.02, [](const betamu::core::EstimatorOutputs& o) { return double(o.mu_lateral); }},
    {"speed", 0.02, [](const betamu::core::EstimatorOutputs& o) { return double(o.speed_mps); }},
    {"fx_fl", 30.0, [](const betamu::core::EstimatorOutputs& o) { return double(o.fx_n[0]); }},
    {"fx_rl", 30.0, [](const betamu::core::EstimatorOutputs& o) { return double(o.fx_n[2]); }},
    {"yawmom", 30.0, [](const betamu::core::EstimatorOutputs& o) { return double(o.yaw_moment_nm); }},
    {"identified", 0.5, [](const betamu::core::EstimatorOutputs& o) { return o.status.flags.mu_identified ? 1.0 : 0.0; }},
    {"lon_active", 0.5, [](const betamu::core::EstimatorOutputs& o) { return o.mu_longitudinal_active ? 1.0 : 0.0; }},
    {"c_scale", 0.005, [](const betamu::core::EstimatorOutputs& o) { return double(o.cornering_scale); }},
    {"lat_active", 0.5, [](const betamu::core::EstimatorOutputs& o) { return o.mu_lateral_active ? 1.0 : 0.0; }},
};
}  // namespace

int main(int argc, char** argv) {
  std::string scenario;
  long step = 250;
  CLI::App app{"accuracy-phase-sweep: how much the published outputs depend on the tick phase\n"
               "(docs/observer.md, \"Tick phase\"): SCENARIO replayed at tick shifts of STEP_US up\n"
               "to 10 ms, each run against the unshifted one (a debugging aid for the core)."};
  bool list = false;
  app.add_flag("--list", list, "print the scenario names and exit");
  app.add_option("SCENARIO", scenario, "scenario name (config/scenarios/NAME.toml, see --list) or path");
  app.add_option("STEP_US", step, "shift step, us (default 250)")->check(CLI::Range(1L, 9999L));
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "accuracy-phase-sweep")) return *rc;
  if (list) {
    for (const std::string& name : betamu::sim::list_scenarios()) std::printf("%s\n", name.c_str());
    return 0;
  }
  if (scenario.empty()) {
    std::fprintf(stderr, "accuracy-phase-sweep: SCENARIO is required (see --list)\nrun accuracy-phase-sweep --help for usage\n");
    return betamu::version::kExitBadArguments;
  }
  {
    // An unknown name is a usage error (exit 2), as in every program.
    const std::vector<std::string> names = betamu::sim::list_scenarios();
    if (std::find(names.begin(), names.end(), scenario) == names.end() && !std::filesystem::exists(scenario)) {
      std::fprintf(stderr, "accuracy-phase-sweep: no scenario '%s'; see --list\n", scenario.c_str());
      return betamu::version::kExitBadArguments;
    }
  }
  betamu::Params p;
  std::string err;
  if (!betamu::accuracy::default_vehicle(p, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  betamu::accuracy::ScenarioRun base;
  if (!betamu::accuracy::run_scenario(scenario, p, base, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  const auto& bt = base.replay.ticks;
  const std::uint64_t t0 = bt.front().time_us;
  double worst_share = 1.0;
  for (long shift = step; shift < 10000; shift += step) {
    betamu::accuracy::ScenarioRun r;
    if (!betamu::accuracy::run_scenario(scenario, p, r, err, shift)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      return 1;
    }
    std::size_t n = 0, ok = 0, j = 0;
    double dbeta = 0.0, dmu = 0.0, t_dbeta = 0.0;
    double first[sizeof(kProbes) / sizeof(kProbes[0])];
    for (double& f : first) f = std::nan("");  // not yet off (a time may be negative)
    for (const auto& tk : r.replay.ticks) {
      while (j + 1 < bt.size() &&
             std::llabs(static_cast<long long>(bt[j + 1].time_us) - static_cast<long long>(tk.time_us)) <
                 std::llabs(static_cast<long long>(bt[j].time_us) - static_cast<long long>(tk.time_us)))
        ++j;
      if (j + 1 >= bt.size()) break;
      const auto& ob = bt[j].report.outputs;
      const auto& o = tk.report.outputs;
      const double ts = double(static_cast<long long>(tk.time_us) - static_cast<long long>(t0)) * 1e-6;  // the shifted run may start before t0
      for (std::size_t q = 0; q < sizeof(kProbes) / sizeof(kProbes[0]); ++q) {
        if (std::isnan(first[q]) && std::fabs(kProbes[q].get(o) - kProbes[q].get(ob)) > kProbes[q].tol)
          first[q] = ts;
      }
      if (!ob.status.flags.beta_valid || !o.status.flags.beta_valid) continue;
      ++n;
      const double d = std::fabs(double(o.beta_rad - ob.beta_rad)) * 57.29578;
      const double per = std::fabs(double(bt[j + 1].report.outputs.beta_rad - ob.beta_rad)) * 57.29578;
      if (d <= std::fmax(0.05, per)) ++ok;
      if (d > dbeta) {
        dbeta = d;
        t_dbeta = ts;
      }
      dmu = std::fmax(dmu, std::fabs(double(o.mu - ob.mu)));
    }
    const double share = n ? double(ok) / double(n) : 1.0;
    worst_share = std::fmin(worst_share, share);
    std::printf("shift %5ld us: %6.2f %% agree, max dbeta %.3f deg at %.2f s, max dmu %.3f; first off:",
                shift, 100.0 * share, dbeta, t_dbeta, dmu);
    for (std::size_t q = 0; q < sizeof(kProbes) / sizeof(kProbes[0]); ++q)
      if (!std::isnan(first[q])) std::printf(" %s@%.2f", kProbes[q].name, first[q]);
    std::printf("\n");
  }
  std::printf("worst share %.2f %%\n", 100.0 * worst_share);
  return 0;
}
