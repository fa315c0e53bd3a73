// betamu-replay: offline, deterministic replay of a candump log through the
// firmware's control task (docs/interfaces.md).
//
//   betamu-replay [--vehicle FILE.toml] [--period-ms N] [--output OUT.log]
//                 [--csv OUT.csv] [--interface NAME] [--summary-json OUT.json] LOG
//
// LOG: candump -l/-L, Vector ASC, either gzip-compressed, or "-" for standard
// input (betamu/canlog/log_reader.hpp).
//
// Everything is read and checked before the first tick: a bad log, an
// unreadable file or a bad configuration gives "FILE:LINE: reason" (or
// "FILE: reason") on stderr, exit status 2 and no output at all.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "betamu/version/version.hpp"
#include "betamu/canlog/candump_log.hpp"
#include "betamu/canlog/log_reader.hpp"
#include "betamu/config/loader.hpp"
#include "betamu/replay/replay.hpp"
#include "betamu/replay/summary.hpp"

namespace {

constexpr int kExitBad = betamu::config::kExitBadInput;

int fail(const std::string& message) {
  std::cerr << "betamu-replay: " << message << "\n";
  return kExitBad;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"betamu-replay: replays a candump log through the betamu control task"};
  std::string vehicle = betamu::config::default_vehicle_path();
  int period_ms = 0;
  std::string output;
  std::string csv;
  std::string log_path;
  bool no_linear = false;
  app.footer(
      "Ticks every period from the first frame while <= the last frame; every frame stamped at or\n"
      "before a tick is delivered before it. A gap of more than 60 s between consecutive frames is\n"
      "replayed as a restart: no ticks inside it, the grid restarts at the next frame, the inputs\n"
      "count as missing across it (the observer is re-initialised), and a line on stderr names it.");
  app.add_option("--vehicle", vehicle, "vehicle file (TOML)");
  app.add_option("--period-ms", period_ms, "control period, ms (default: the vehicle file's, else 10)");
  app.add_option("--output", output, "write the published frames here (candump -L) instead of stdout");
  app.add_option("--csv", csv, "write one row per tick here");
  app.add_flag("--no-linear", no_linear, "do not run the linear baseline (beta_linear = 0)");
  std::string summary_json;
  app.add_option("--summary-json", summary_json,
                 "write what the replay saw (frames per ID accepted and rejected by reason, lost, "
                 "unknown IDs, FaultCode histogram, ...) here as JSON (docs/replay-summary.md); "
                 "the same is always printed on stderr");
  std::string interface;
  app.add_option("--interface", interface,
                 "replay only this interface's frames (required when the log has several; "
                 "an ASC channel N is chN)");
  app.add_option("LOG", log_path,
                 "CAN log: candump -l/-L or Vector ASC, optionally gzip-compressed; - reads "
                 "standard input")->required();
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "betamu-replay")) return *rc;

  betamu::replay::ReplayOptions opt;
  std::string error;
  if (!betamu::config::load_vehicle_file(vehicle, opt.params, error)) return fail(error);
  if (app.count("--period-ms") > 0) {
    if (period_ms < 1 || period_ms > 100) {
      return fail("--period-ms: " + std::to_string(period_ms) + " is outside 1..100");
    }
    opt.params.observer.period_ms = static_cast<std::uint32_t>(period_ms);
  }
  opt.linear_baseline = !no_linear;

  std::vector<betamu::canlog::LogRecord> records;
  betamu::canlog::LogReadOptions read_opt;
  read_opt.interface = interface;
  betamu::canlog::LogReadInfo read_info;
  if (!betamu::canlog::read_any_log(log_path, read_opt, records, read_info, error)) return fail(error);

  betamu::replay::ReplayResult result;
  if (!betamu::replay::run_replay(records, opt, result, error)) {
    return fail((log_path == "-" ? std::string("<stdin>") : log_path) + ": " + error);
  }

  // Open every output before writing any of them.
  std::ofstream out_file;
  std::ofstream csv_file;
  std::ofstream summary_file;
  if (!output.empty()) {
    out_file.open(output, std::ios::out | std::ios::trunc);
    if (!out_file) return fail(output + ": cannot open for writing");
  }
  if (!csv.empty()) {
    csv_file.open(csv, std::ios::out | std::ios::trunc);
    if (!csv_file) return fail(csv + ": cannot open for writing");
  }
  if (!summary_json.empty()) {
    summary_file.open(summary_json, std::ios::out | std::ios::trunc);
    if (!summary_file) return fail(summary_json + ": cannot open for writing");
  }
  std::ostream& out = output.empty() ? std::cout : out_file;
  for (const auto& r : result.sent) out << betamu::canlog::format_line(r) << '\n';
  out.flush();
  if (!out) return fail((output.empty() ? std::string("stdout") : output) + ": write error");
  if (csv_file.is_open()) {
    csv_file << betamu::replay::csv_header() << '\n';
    for (const auto& t : result.ticks) csv_file << betamu::replay::csv_row(t) << '\n';
    csv_file.flush();
    if (!csv_file) return fail(csv + ": write error");
  }
  betamu::replay::SummaryContext summary_ctx;
  summary_ctx.version = betamu::version::kVersion;
  summary_ctx.git_revision = betamu::version::kGitRevision;
  summary_ctx.log_path = log_path;
  summary_ctx.interface = interface;
  summary_ctx.other_events = read_info.other_events;
  if (summary_file.is_open()) {
    summary_file << betamu::replay::summary_json(result, opt.params, summary_ctx) << '\n';
    summary_file.flush();
    if (!summary_file) return fail(summary_json + ": write error");
  }
  if (read_info.other_events > 0) {
    std::cerr << "betamu-replay: skipped " << read_info.other_events
              << " ASC event line(s) that are not frames\n";
  }
  for (const auto& g : result.gaps) {
    std::cerr << "betamu-replay: " << log_path << ": gap of "
              << betamu::replay::format_time_s(g.first_after_us - g.last_before_us)
              << " s between frames at " << betamu::replay::format_time_s(g.last_before_us)
              << " and " << betamu::replay::format_time_s(g.first_after_us)
              << ": replayed as a restart (no ticks inside, observer re-initialised)\n";
  }
  if (result.skipped_fd > 0 || result.skipped_error > 0) {
    std::cerr << "betamu-replay: skipped " << result.skipped_fd << " CAN FD frame(s) and "
              << result.skipped_error << " error frame(s)\n";
  }
  std::cerr << betamu::replay::summary_text(result, opt.params, summary_ctx);
  return 0;
}
