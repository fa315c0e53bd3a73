#include "scenario_run.hpp"

#include <sstream>

#include "betamu/config/loader.hpp"
#include "betamu/sim/can_output.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/truth_csv.hpp"

namespace betamu::accuracy {

bool default_vehicle(Params& out, std::string& error) {
  return config::load_vehicle_file(std::string(BETAMU_SOURCE_DIR) +
                                       "/config/vehicles/compact-4wm-ev.toml",
                                   out, error);
}

namespace {
bool run(const sim::Scenario& sc, const std::string& name, const Params& p, ScenarioRun& out,
         std::string& error, long tick_shift_us, const Params* observer, bool ticks_on_the_clock) {
  sim::SimOptions so;
  so.seed = 1;
  if (!sim::simulate(sc, p, so, out.sim, error)) return false;
  std::vector<canlog::LogRecord> log;
  for (const hal::TimedCanFrame& f : sim::to_timed_frames(out.sim.messages)) {
    canlog::LogRecord r;
    r.time_us = f.time_us;
    r.iface = "vcan0";
    r.frame = f.frame;
    log.push_back(r);
  }
  // Tick phase: a frame no one decodes (ID 0x7F0), placed so that the
  // replay's ticks (t0 + k period, t0 the first frame) fall tick_shift_us
  // later relative to the simulator's frames.
  {
    const long shift = tick_shift_us % 10000;
    if (shift > 0 && !log.empty() && log.front().time_us > 10000u) {
      canlog::LogRecord r = log.front();
      r.time_us -= static_cast<std::uint64_t>(10000 - shift);
      r.frame.id = 0x7F0;
      log.insert(log.begin(), r);
    }
  }
  if (ticks_on_the_clock && !log.empty()) {
    canlog::LogRecord r = log.front();
    r.time_us = sim::kEpochUs;  // simulation time 0 (a multiple of 10 ms)
    r.frame.id = 0x7F0;
    log.insert(log.begin(), r);
  }
  replay::ReplayOptions ro;
  ro.params = observer != nullptr ? *observer : p;
  ro.linear_baseline = true;
  if (!replay::run_replay(log, ro, out.replay, error)) return false;
  std::string est = replay::csv_header() + "\n";
  for (const replay::ReplayTick& t : out.replay.ticks) est += replay::csv_row(t) + "\n";
  if (!eval::parse_csv(est, name + ".replay.csv", out.estimate, error)) return false;
  std::ostringstream truth;
  sim::write_truth_csv(truth, out.sim.truth);
  if (!eval::parse_csv(truth.str(), name + ".truth.csv", out.truth, error)) return false;
  eval::EvalOptions eo;
  eo.min_speed_mps = ro.params.observer.min_speed_mps;
  if (!eval::evaluate(out.estimate, out.truth, eo, out.nonlinear, error)) return false;
  eo.beta_column = "beta_linear";
  return eval::evaluate(out.estimate, out.truth, eo, out.linear, error);
}
}  // namespace

bool run_scenario(const std::string& name, const Params& p, ScenarioRun& out, std::string& error,
                  long tick_shift_us, const Params* observer) {
  sim::Scenario sc;
  if (!sim::load_scenario(name, sc, error)) return false;
  return run(sc, name, p, out, error, tick_shift_us, observer, false);
}

bool run_scenario_on_the_clock(const sim::Scenario& sc, const std::string& name, const Params& p,
                               ScenarioRun& out, std::string& error) {
  return run(sc, name, p, out, error, 0, nullptr, true);
}

std::size_t truth_row_at(const ScenarioRun& r, double t_s) {
  const std::uint64_t t_us = static_cast<std::uint64_t>(t_s * 1e6 + 0.5);
  std::size_t best = 0;
  for (std::size_t i = 0; i < r.sim.truth.size(); ++i) {
    if (r.sim.truth[i].t_us <= t_us) best = i;
  }
  return best;
}

}  // namespace betamu::accuracy
