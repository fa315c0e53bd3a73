// betamu-change-indication: the change indicator (docs/change-indication.md).
// For each scenario of kScenarios: the simulator (seed 1, the default vehicle)
// -> candump records -> betamu_replay's run_replay (the firmware's control
// task on the virtual clock, as betamu-replay runs it) -> one text file of
// what the control task published and computed, tick by tick:
//   F lines, every tick: the tick's time and every frame published that tick
//     as ID#DATA (hex), in the order sent; any number of frames per tick;
//   D lines, every kDiagEvery-th tick: the diagnostics of the tick report
//     (every EstimatorOutputs field, then the replay CSV's columns that are
//     not among them), floats with %.6g, flags 0/1, ages in integer us;
//   S line at the end: the task's statistics (integers).
//
//   betamu-change-indication --out DIR [--expected DIR] [SCENARIO...]
//
// --out writes DIR/<scenario>.txt; --expected compares each written file byte
// for byte with DIR/<scenario>.txt, prints the first differing lines (and the
// D columns that differ) and exits 1 on any difference or a missing file.
// tools/change-indication runs this (with --update it replaces the committed
// files); the ctest test change_indication runs it with --expected.
#include <sys/stat.h>

#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "betamu/version/version.hpp"
#include "betamu/canlog/candump_log.hpp"
#include "betamu/config/loader.hpp"
#include "betamu/replay/replay.hpp"
#include "betamu/sim/can_output.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/simulator.hpp"

namespace {

using betamu::replay::ReplayTick;

/// The recorded scenarios: a lane change (the paper's Fig. 4), traction then
/// cornering with mu identification on mu 0.5 (Fig. 5), a sine with dwell on
/// the magic-formula tire, and two fault scenarios on the lane change:
/// dropouts of every kind of input frame (timeouts, re-initialisation rules)
/// and bad CRCs (the receive checks, FaultCode 5).
const char* const kScenarios[] = {"fig4_lane_change", "fig5_const_steer_accel_mu05",
                                  "sine_dwell_80kmh_mf", "fault_dropout", "fault_bad_crc"};

/// A D line every this many ticks (50 ms at 10 ms): keeps the files at about
/// 1 MB together while every frame is kept; any change of the estimator's
/// states shows within one D interval (they carry over from tick to tick).
constexpr std::size_t kDiagEvery = 5;

std::string fmt_float(float v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", static_cast<double>(v));
  return buf;
}

struct Column {
  const char* name;
  std::function<std::string(const ReplayTick&)> value;
};

#define BETAMU_F(field) {#field, [](const ReplayTick& t) { return fmt_float(t.report.outputs.field); }}
#define BETAMU_B(field) \
  {#field, [](const ReplayTick& t) { return std::string(t.report.outputs.field ? "1" : "0"); }}

// A status flag (EstimatorOutputs::status), named by the flag alone.
#define BETAMU_S(flag) \
  {#flag, [](const ReplayTick& t) { return std::string(t.report.outputs.status.flags.flag ? "1" : "0"); }}

#define BETAMU_DIAG_F(field, init, doc) BETAMU_F(field),
#define BETAMU_DIAG_B(field, doc) BETAMU_B(field),
#define BETAMU_DIAG_K(field, doc) \
  BETAMU_F(field[0][0]), BETAMU_F(field[0][1]), BETAMU_F(field[1][0]), BETAMU_F(field[1][1]),

std::vector<Column> columns() {
  std::vector<Column> c = {
      // EstimatorOutputs, in declaration order; the status flags where the
      // recorded files have them (before the word, status.hpp, replaced
      // the loose flags).
      BETAMU_F(beta_rad), BETAMU_F(yaw_rate_est_radps), BETAMU_F(alpha_front_rad),
      BETAMU_F(alpha_rear_rad), BETAMU_F(mu), BETAMU_F(mu_model), BETAMU_F(mu_uncertainty),
      BETAMU_S(lower_bound_valid), BETAMU_S(mu_from_longitudinal), BETAMU_S(mu_from_lateral),
      BETAMU_S(mu_held), BETAMU_F(mu_confidence), BETAMU_F(speed_mps), BETAMU_F(yaw_moment_nm),
      BETAMU_F(fx_n[0]), BETAMU_F(fx_n[1]), BETAMU_F(fx_n[2]), BETAMU_F(fx_n[3]),
      BETAMU_F(fz_n[0]), BETAMU_F(fz_n[1]), BETAMU_F(fz_n[2]), BETAMU_F(fz_n[3]),
      BETAMU_S(beta_valid), BETAMU_S(mu_identified), BETAMU_S(tire_saturation),
      BETAMU_S(numeric_guard), BETAMU_S(speed_valid), BETAMU_S(speed_from_ground),
      // The diagnostics, from their one declaration (estimator.hpp).
      BETAMU_ESTIMATOR_DIAGNOSTICS(BETAMU_DIAG_F, BETAMU_DIAG_F, BETAMU_DIAG_B, BETAMU_DIAG_K)
      // The replay CSV's other columns (docs/control-task.md, betamu-replay).
      {"beta_linear", [](const ReplayTick& t) { return fmt_float(t.report.beta_linear_rad); }},
      {"beta_linear_valid",
       [](const ReplayTick& t) { return std::string(t.report.beta_linear_valid ? "1" : "0"); }},
      {"published_beta_valid",
       [](const ReplayTick& t) {
         return std::string(t.report.beta_mu.status.flags.beta_valid ? "1" : "0");
       }},
      {"degraded",
       [](const ReplayTick& t) {
         return std::string(t.report.beta_mu.status.flags.degraded ? "1" : "0");
       }},
      {"fault_code",
       [](const ReplayTick& t) { return std::to_string(t.report.observer_state.fault_code); }},
      {"task_numeric_guard",
       [](const ReplayTick& t) { return std::string(t.report.conditions.numeric_guard ? "1" : "0"); }},
      {"yaw_rate_meas", [](const ReplayTick& t) { return fmt_float(t.report.inputs.yaw_rate_radps); }},
      {"lat_accel_meas", [](const ReplayTick& t) { return fmt_float(t.report.inputs.lat_accel_mps2); }},
      {"long_accel_meas",
       [](const ReplayTick& t) { return fmt_float(t.report.inputs.long_accel_mps2); }},
      {"road_wheel_angle",
       [](const ReplayTick& t) { return fmt_float(t.report.inputs.road_wheel_angle_rad); }},
  };
  // Frame ages, integer us ("-" before the first frame of that input).
  const std::pair<const char*, betamu::protocol::RxMsg> ages[] = {
      {"imu_age_us", betamu::protocol::RxMsg::Imu},
      {"steering_age_us", betamu::protocol::RxMsg::Steering}};
  for (const auto& [col, msg] : ages) {
    const auto i = static_cast<std::uint32_t>(msg);
    c.push_back({col, [i](const ReplayTick& t) {
                   return t.report.frame_seen[i] ? std::to_string(t.report.frame_age_us[i])
                                                 : std::string("-");
                 }});
  }
  return c;
}

#undef BETAMU_F
#undef BETAMU_B

std::string hex_frame(const betamu::hal::CanFrame& f) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%03" PRIX32 "#", f.id);
  std::string s = buf;
  for (std::uint8_t j = 0; j < f.len && j < sizeof f.data; ++j) {
    std::snprintf(buf, sizeof buf, "%02X", f.data[j]);
    s += buf;
  }
  return s;
}

bool generate(const std::string& name, std::string& text, std::string& error) {
  namespace sim = betamu::sim;
  betamu::Params vehicle;
  if (!betamu::config::load_vehicle_file(betamu::config::default_vehicle_path(), vehicle, error)) {
    return false;
  }
  sim::Scenario scenario;
  if (!sim::load_scenario(name, scenario, error)) return false;
  sim::SimOptions opt;
  opt.seed = 1;
  sim::SimResult simulated;
  if (!sim::simulate(scenario, vehicle, opt, simulated, error)) return false;
  std::vector<betamu::canlog::LogRecord> log;
  for (const auto& f : sim::to_timed_frames(simulated.messages)) {
    betamu::canlog::LogRecord r;
    r.time_us = f.time_us;
    r.iface = "vcan0";
    r.frame = f.frame;
    log.push_back(r);
  }
  betamu::replay::ReplayOptions ro;
  ro.params = vehicle;
  ro.linear_baseline = true;
  betamu::replay::ReplayResult res;
  if (!betamu::replay::run_replay(log, ro, res, error)) return false;

  const std::vector<Column> cols = columns();
  std::ostringstream o;
  o << "# betamu change indication: " << name << " (config/scenarios/" << name
    << ".toml), seed 1, the default vehicle,\n"
       "# simulated and replayed through the control task in process (betamu-sim | betamu-replay).\n"
       "# Do not edit: regenerate with tools/change-indication --update (docs/change-indication.md).\n"
       "# F <tick time s> <ID>#<DATA>...: every frame published that tick, every tick.\n"
       "# D <tick time s> <values>: every "
    << kDiagEvery << "th tick from the first, columns:\n#";
  for (const Column& c : cols) o << ' ' << c.name;
  o << '\n';
  std::size_t s = 0;
  for (std::size_t k = 0; k < res.ticks.size(); ++k) {
    const ReplayTick& t = res.ticks[k];
    const std::string ts = betamu::replay::format_time_s(t.time_us);
    o << "F " << ts;
    for (; s < res.sent.size() && res.sent[s].time_us == t.time_us; ++s) {
      o << ' ' << hex_frame(res.sent[s].frame);
    }
    o << '\n';
    if (k % kDiagEvery == 0) {
      o << "D " << ts;
      for (const Column& c : cols) o << ' ' << c.value(t);
      o << '\n';
    }
  }
  if (s != res.sent.size()) {
    error = "a sent frame without its tick";
    return false;
  }
  const betamu::task::TaskStatistics& st = res.stats;
  o << "S ticks " << res.ticks.size() << " frames " << res.sent.size() << " cycles " << st.cycles
    << " overruns " << st.overruns << " accepted";
  for (std::uint32_t v : st.accepted) o << ' ' << v;
  o << " rejected";
  for (std::uint32_t v : st.rejected) o << ' ' << v;
  o << " ignored";
  for (std::uint32_t v : st.ignored) o << ' ' << v;
  o << " unknown " << st.unknown_frames << " drain_limit_hits " << st.drain_limit_hits
    << " tx_frames " << st.tx_frames << " tx_failures " << st.tx_failures << " estimator_resets "
    << st.estimator_resets << '\n';
  text = o.str();
  return true;
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  std::string line;
  while (std::getline(in, line)) v.push_back(line);
  return v;
}

std::vector<std::string> split_words(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  std::string w;
  while (in >> w) v.push_back(w);
  return v;
}

/// Prints the first differences of two texts; true when they are equal.
bool compare(const std::string& name, const std::string& expected, const std::string& actual) {
  if (expected == actual) return true;
  const std::vector<std::string> e = split_lines(expected);
  const std::vector<std::string> a = split_lines(actual);
  const std::vector<Column> cols = columns();
  std::cerr << "change indication: " << name << ": differs from the committed file ("
            << e.size() << " lines committed, " << a.size() << " now)\n";
  int shown = 0;
  for (std::size_t i = 0; i < std::max(e.size(), a.size()) && shown < 5; ++i) {
    const std::string el = i < e.size() ? e[i] : "<end of file>";
    const std::string al = i < a.size() ? a[i] : "<end of file>";
    if (el == al) continue;
    ++shown;
    const std::vector<std::string> ew = split_words(el), aw = split_words(al);
    if (ew.size() == aw.size() && ew.size() == cols.size() + 2 && ew[0] == "D" && aw[0] == "D" &&
        ew[1] == aw[1]) {
      // A diagnostic line: the columns that differ, committed -> now.
      std::cerr << "  line " << i + 1 << ", D at " << ew[1] << ":";
      for (std::size_t j = 2; j < ew.size(); ++j) {
        if (ew[j] != aw[j]) std::cerr << ' ' << cols[j - 2].name << ' ' << ew[j] << " -> " << aw[j];
      }
      std::cerr << '\n';
    } else {
      std::cerr << "  line " << i + 1 << ":\n    committed: " << el << "\n    now:       " << al << '\n';
    }
  }
  if (expected.size() != actual.size() && e == a) std::cerr << "  (line endings or final newline)\n";
  return false;
}

bool read_file(const std::string& path, std::string& text) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::ostringstream ss;
  ss << f.rdbuf();
  text = ss.str();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out_dir, expected_dir;
  std::vector<std::string> names;
  CLI::App app{"betamu-change-indication: writes DIR/<scenario>.txt, the control task's per-tick\n"
               "outputs (docs/change-indication.md); with --expected compares them byte for byte\n"
               "with the committed files, exit 1 on a difference."};
  app.add_option("--out", out_dir, "directory to write the files into (required)");
  app.add_option("--expected", expected_dir, "directory of the committed files to compare with");
  app.add_option("SCENARIO", names, "scenarios (default: all of the indicator's, see --list)");
  bool list = false;
  app.add_flag("--list", list, "print the indicator's scenarios and exit");
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "betamu-change-indication"))
    return *rc;
  if (list) {
    for (const char* name : kScenarios) std::cout << name << '\n';
    return 0;
  }
  if (out_dir.empty()) {
    std::cerr << "betamu-change-indication: --out DIR is required\n"
                 "run betamu-change-indication --help for usage\n";
    return betamu::version::kExitBadArguments;
  }
  if (names.empty()) names.assign(std::begin(kScenarios), std::end(kScenarios));
  ::mkdir(out_dir.c_str(), 0755);
  bool same = true;
  for (const std::string& name : names) {
    std::string text, error;
    if (!generate(name, text, error)) {
      std::cerr << "betamu-change-indication: " << name << ": " << error << '\n';
      return 2;
    }
    const std::string path = out_dir + "/" + name + ".txt";
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << text;
    f.close();
    if (!f) {
      std::cerr << "betamu-change-indication: " << path << ": write error\n";
      return 2;
    }
    if (!expected_dir.empty()) {
      std::string committed;
      const std::string epath = expected_dir + "/" + name + ".txt";
      if (!read_file(epath, committed)) {
        std::cerr << "change indication: " << epath << ": missing (tools/change-indication --update)\n";
        same = false;
      } else if (!compare(name, committed, text)) {
        same = false;
      }
    }
  }
  if (!same) {
    std::cerr << "change indication: the control task's outputs changed. A behaviour change is\n"
                 "regenerated with tools/change-indication --update and reviewed in its diff;\n"
                 "one that a toolchain update causes is regenerated in a commit of its own.\n";
    return 1;
  }
  return 0;
}
