// betamu-sim: simulates a scenario on a vehicle and writes the sensors' CAN
// frames as a candump -L log and the true vehicle states as CSV
// (docs/interfaces.md, docs/simulator.md).
//
//   betamu-sim --list
//   betamu-sim [--vehicle FILE.toml] [--seed N] SCENARIO --log OUT.log --truth OUT.csv
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "betamu/version/version.hpp"
#include "betamu/config/loader.hpp"
#include "betamu/protocol/rx_check.hpp"
#include "betamu/sim/can_output.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/simulator.hpp"
#include "betamu/sim/truth_csv.hpp"

namespace {

constexpr int kExitBad = betamu::config::kExitBadInput;

int list() {
  for (const auto& name : betamu::sim::list_scenarios()) {
    betamu::sim::Scenario sc;
    std::string error;
    if (betamu::sim::load_scenario(name, sc, error)) {
      std::printf("%-32s %5.1f s  %s\n", name.c_str(), sc.duration_s, sc.description.c_str());
    } else {
      std::printf("%-32s (invalid: %s)\n", name.c_str(), error.c_str());
    }
  }
  return 0;
}

// The injected frame faults as JSON (schema 1, docs/simulator.md): per frame
// of the matrix, whether the vehicle sends it, its transmissions, those a
// receiver must reject by reason (dlc, crc, counter: the reason its checks
// give first) and the transmissions dropped.
bool write_injected(const std::string& path, const std::string& scenario,
                    const betamu::sim::SimResult& r, std::string& error) {
  std::ofstream f(path, std::ios::out | std::ios::trunc);
  if (!f) {
    error = path + ": cannot open for writing";
    return false;
  }
  std::string name;
  for (const char ch : scenario) {
    if (ch == '"' || ch == '\\' || static_cast<unsigned char>(ch) < 0x20u) continue;
    name += ch;
  }
  static const char* const kNames[] = {"IMU",           "STEERING",           "WHEEL_SPEED_FRONT",
                                       "WHEEL_SPEED_REAR", "MOTOR_CURRENT_FRONT", "MOTOR_CURRENT_REAR",
                                       "GROUND_SPEED"};
  static_assert(sizeof kNames / sizeof kNames[0] == betamu::sim::kFrameCount, "one name per frame");
  f << "{\"schema\":1,\"scenario\":\"" << name << "\",\"frames\":[";
  for (std::size_t i = 0; i < betamu::sim::kFrameCount; ++i) {
    char id[8];
    std::snprintf(id, sizeof id, "0x%03X",
                  static_cast<unsigned>(betamu::protocol::rx_id_of(static_cast<betamu::protocol::RxMsg>(i))));
    f << (i > 0 ? "," : "") << "{\"name\":\"" << kNames[i] << "\",\"id\":\"" << id
      << "\",\"sent\":" << (r.sent[i] ? "true" : "false") << ",\"transmitted\":" << r.transmitted[i]
      << ",\"rejected\":{\"total\":" << r.rejected_on_purpose[i] << ",\"crc\":" << r.rejected_crc[i]
      << ",\"counter\":" << r.rejected_counter[i] << ",\"dlc\":" << r.rejected_dlc[i]
      << "},\"dropped\":" << r.dropped[i] << "}";
  }
  f << "]}\n";
  f.flush();
  if (!f) {
    error = path + ": write error";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"betamu-sim: vehicle simulator writing CAN logs with ground truth"};
  bool do_list = false;
  std::string vehicle_path = betamu::config::default_vehicle_path();
  std::uint64_t seed = 1;
  std::string scenario;
  std::string log_path;
  std::string truth_path;
  double duration = -1.0;
  std::uint32_t truth_every = 1;
  std::uint32_t step_us = 1000;
  app.add_flag("--list", do_list, "list the shipped scenarios and exit");
  app.add_option("--vehicle", vehicle_path, "vehicle file (default: the default vehicle)");
  app.add_option("--seed", seed, "random seed of noise, phases and jitter (default 1)");
  app.add_option("--log", log_path, "candump -L log to write (interface vcan0)");
  app.add_option("--truth", truth_path, "truth CSV to write");
  std::string injected_path;
  app.add_option("--injected", injected_path,
                 "write the injected frame faults here (JSON: per frame, the transmissions a "
                 "receiver must reject by reason, and those dropped; docs/simulator.md)");
  app.add_option("--duration", duration, "simulate at most this long, s (default: the scenario's)")
      ->check(CLI::Range(0.0, 600.0));
  app.add_option("--truth-every", truth_every, "a truth row every N integration steps (default 1)")
      ->check(CLI::Range(1u, 1000u));
  app.add_option("--step-us", step_us, "integration step, us (default 1000)")
      ->check(CLI::Range(100u, 5000u));
  double reach = -1.0;
  double reach_tolerance = 0.02;
  double excitation_scale = 1.0;
  app.add_option("--scale-excitation", excitation_scale,
                 "multiply the excitation (steering, else the drive torque) by this")
      ->check(CLI::Range(0.0, 1e4));
  app.add_option("--reach", reach,
                 "scale the excitation so that the truth's utilisation u, sustained for 0.2 s, "
                 "reaches this level (prints the factor)")
      ->check(CLI::Range(0.05, 1.0));
  double reach_peak = -1.0;
  app.add_option("--reach-peak", reach_peak,
                 "scale the excitation so that the larger axle's peak ratio (the mean of its wheels' "
                 "slip over their force-peak slip, truth CSV peak_ratio_*), sustained for 0.2 s, "
                 "reaches this level: a run past the force peak (prints the factor)")
      ->check(CLI::Range(0.05, 10.0));
  app.add_option("--reach-tolerance", reach_tolerance, "accepted |sustained u - level| (default 0.02)")
      ->check(CLI::Range(0.001, 0.5));
  app.add_option("SCENARIO", scenario, "scenario name (config/scenarios/NAME.toml) or path");
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "betamu-sim")) return *rc;
  if (do_list) return list();
  if (scenario.empty()) {
    std::cerr << "betamu-sim: SCENARIO is required (betamu-sim --list shows them)\n";
    return kExitBad;
  }
  if (log_path.empty() && truth_path.empty() && injected_path.empty()) {
    std::cerr << "betamu-sim: give --log OUT.log and/or --truth OUT.csv (and/or --injected OUT.json)\n";
    return kExitBad;
  }
  betamu::Params params;
  std::string error;
  if (!betamu::config::load_vehicle_file(vehicle_path, params, error)) {
    std::cerr << error << "\n";
    return kExitBad;
  }
  betamu::sim::Scenario sc;
  if (!betamu::sim::load_scenario(scenario, sc, error)) {
    std::cerr << error << "\n";
    return kExitBad;
  }
  betamu::sim::SimOptions opt;
  opt.seed = seed;
  opt.duration_s = duration;
  opt.truth_every = truth_every;
  opt.step_us = step_us;
  if (excitation_scale != 1.0 && !betamu::sim::scale_excitation(sc, excitation_scale, error)) {
    std::cerr << error << "\n";
    return kExitBad;
  }
  if (reach > 0.0 && reach_peak > 0.0) {
    std::cerr << "betamu-sim: give --reach or --reach-peak, not both\n";
    return kExitBad;
  }
  if (reach > 0.0 || reach_peak > 0.0) {
    const bool peak = reach_peak > 0.0;
    betamu::sim::ReachResult rr;
    if (!betamu::sim::reach_utilisation(sc, params, opt, peak ? reach_peak : reach, reach_tolerance, 0.2, rr,
                                        error, peak ? betamu::sim::ReachMeasure::PeakRatio
                                                    : betamu::sim::ReachMeasure::Utilisation)) {
      std::cerr << error << "\n";
      return kExitBad;
    }
    std::printf("reach %.3f: excitation x %.6g, sustained %s %.4f (%d runs)\n", peak ? reach_peak : reach,
                rr.scale * excitation_scale, peak ? "peak ratio" : "u", rr.achieved, rr.runs);
  }
  betamu::sim::SimResult result;
  if (!betamu::sim::simulate(sc, params, opt, result, error)) {
    std::cerr << error << "\n";
    return kExitBad;
  }
  if (!log_path.empty() && !betamu::sim::write_candump_log(log_path, result.messages, error)) {
    std::cerr << error << "\n";
    return kExitBad;
  }
  if (!truth_path.empty() && !betamu::sim::write_truth_csv(truth_path, result.truth, error)) {
    std::cerr << error << "\n";
    return kExitBad;
  }
  if (!injected_path.empty() && !write_injected(injected_path, scenario, result, error)) {
    std::cerr << error << "\n";
    return kExitBad;
  }
  return 0;
}
