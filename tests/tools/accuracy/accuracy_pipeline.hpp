// The pipeline of tools/eval in process, for the accuracy target tests:
// simulate a scenario (betamu-sim's library, seed 1, default vehicle), replay
// its frames through the firmware's own control task (betamu-replay's
// library) and score beta and beta_linear with betamu-eval's metrics.
#pragma once

#include <string>
#include <vector>

#include "betamu/canlog/candump_log.hpp"
#include "betamu/eval/metrics.hpp"
#include "betamu/params.hpp"
#include "betamu/replay/replay.hpp"
#include "betamu/sim/can_output.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/simulator.hpp"

#include <CppUTest/TestHarness.h>

namespace betamu_accuracy {

using betamu::eval::Metrics;
using betamu::eval::Table;

struct Run {
  Metrics nonlinear;  ///< beta column
  Metrics linear;     ///< beta_linear column
};

/// The truth columns the metrics need, straight from the simulator's rows.
inline Table truth_table(const betamu::sim::SimResult& r) {
  Table t;
  t.columns = {"t", "beta", "mu", "lat_accel", "vx", "long_accel"};
  t.rows.reserve(r.truth.size());
  for (const auto& row : r.truth) {
    const double time_s = static_cast<double>(betamu::sim::kEpochUs + row.t_us) * 1e-6;
    t.rows.push_back({time_s, row.beta, row.mu, row.lat_accel, row.vx, row.long_accel});
  }
  return t;
}

/// Simulates a scenario and replays it with the observer's parameters `p`.
inline Run simulate_and_score(const std::string& scenario, const betamu::Params& p = betamu::default_params()) {
  betamu::sim::Scenario sc;
  std::string error;
  if (!betamu::sim::load_scenario(scenario, sc, error)) FAIL(error.c_str());
  betamu::sim::SimResult sim;
  betamu::sim::SimOptions opt;
  opt.seed = 1;
  if (!betamu::sim::simulate(sc, betamu::default_params(), opt, sim, error)) FAIL(error.c_str());
  std::vector<betamu::canlog::LogRecord> records;
  records.reserve(sim.messages.size());
  for (const auto& f : betamu::sim::to_timed_frames(sim.messages)) {
    betamu::canlog::LogRecord rec;
    rec.time_us = f.time_us;
    rec.iface = "vcan0";
    rec.frame = f.frame;
    records.push_back(rec);
  }
  betamu::replay::ReplayOptions ro;
  ro.params = p;
  betamu::replay::ReplayResult rr;
  if (!betamu::replay::run_replay(records, ro, rr, error)) FAIL(error.c_str());
  std::string csv = betamu::replay::csv_header() + "\n";
  for (const auto& tick : rr.ticks) csv += betamu::replay::csv_row(tick) + "\n";
  Table replay;
  if (!betamu::eval::parse_csv(csv, scenario + ".replay.csv", replay, error)) FAIL(error.c_str());
  const Table truth = truth_table(sim);
  Run out;
  betamu::eval::EvalOptions eo;
  if (!betamu::eval::evaluate(replay, truth, eo, out.nonlinear, error)) FAIL(error.c_str());
  eo.beta_column = "beta_linear";
  if (!betamu::eval::evaluate(replay, truth, eo, out.linear, error)) FAIL(error.c_str());
  return out;
}

inline betamu::Params with_cornering_stiffness_scaled(double f) {
  betamu::Params p = betamu::default_params();
  p.tire.cornering_stiffness_front_n_per_rad *= static_cast<float>(f);
  p.tire.cornering_stiffness_rear_n_per_rad *= static_cast<float>(f);
  return p;
}

}  // namespace betamu_accuracy
