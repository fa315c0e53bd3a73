// Runs a shipped simulator scenario through the firmware's own control task
// in-process (betamu_sim_can -> betamu_replay -> betamu_eval), the same chain
// as tools/eval, for the accuracy-target tests. Host code.
#pragma once

#include <string>

#include "betamu/eval/metrics.hpp"
#include "betamu/params.hpp"
#include "betamu/replay/replay.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/simulator.hpp"

namespace betamu::accuracy {

struct ScenarioRun {
  sim::SimResult sim;
  replay::ReplayResult replay;
  eval::Table truth;        ///< the truth CSV as a table
  eval::Table estimate;     ///< the replay CSV as a table
  eval::Metrics nonlinear;  ///< metrics of the configured observer (column beta)
  eval::Metrics linear;     ///< metrics of the shadow linear observer (beta_linear)
};

/// The default vehicle file (config/vehicles/compact-4wm-ev.toml).
bool default_vehicle(Params& out, std::string& error);

/// Simulates scenario `name` (config/scenarios) with seed 1 on vehicle p,
/// replays the CAN log through the control task and evaluates both observers.
/// tick_shift_us (0..9999) moves the replay's ticks that much later relative
/// to the frames (the tick phase; the 10 ms period is assumed). observer,
/// when given, is the vehicle file the firmware runs with (p stays the
/// simulated vehicle): a mistuned observer on the true vehicle.
bool run_scenario(const std::string& name, const Params& p, ScenarioRun& out, std::string& error,
                  long tick_shift_us = 0, const Params* observer = nullptr);

/// The same on a scenario already loaded (and edited, e.g. its sender
/// phases), with the replay's ticks on the simulator's clock at multiples of
/// 10 ms (a frame no one decodes, ID 0x7F0, at simulation time 0 starts the grid): a
/// sender of phase P (s) then arrives P after the tick before the one that
/// takes it.
bool run_scenario_on_the_clock(const sim::Scenario& sc, const std::string& name, const Params& p,
                               ScenarioRun& out, std::string& error);

/// Time of the truth row closest to simulation time t_s, as a row index.
std::size_t truth_row_at(const ScenarioRun& r, double t_s);

}  // namespace betamu::accuracy
