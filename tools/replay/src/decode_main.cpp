// betamu-decode: betamu's published frames (BETA_MU, OBSERVER_STATE,
// FRICTION_DETAIL) of a candump log as CSV, one row per tick, in the replay
// CSV's column names (docs/control-task.md); BETAMU_INFO (once a second) on
// stderr: its count, spacing, software version and configuration hash.
//
//   betamu-decode LOG [--align-to PLAYED.log] [--csv OUT.csv]
//
// --align-to shifts the times onto the clock of the log that was played into
// the bus the recording was made on (canplayer re-times frames to "now").
#include <cstdio>
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>

#include "betamu/version/version.hpp"
#include "betamu/canlog/log_reader.hpp"
#include "betamu/replay/decode.hpp"

int main(int argc, char** argv) {
  CLI::App app{"betamu-decode: betamu's published frames of a candump log as CSV"};
  std::string log_path, align_path, csv_path;
  std::string interface;
  app.add_option("LOG", log_path,
                 "CAN log: candump -l/-L or Vector ASC, optionally gzip-compressed; - reads "
                 "standard input")->required();
  app.add_option("--interface", interface, "decode only this interface's frames");
  app.add_option("--align-to", align_path, "the log that was played into the recorded bus");
  app.add_option("--csv", csv_path, "output CSV (default stdout)");
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "betamu-decode")) return *rc;
  std::vector<betamu::canlog::LogRecord> live, played;
  std::string error;
  betamu::canlog::LogReadOptions read_opt;
  read_opt.interface = interface;
  betamu::canlog::LogReadInfo info;
  if (!betamu::canlog::read_any_log(log_path, read_opt, live, info, error)) {
    std::cerr << "betamu-decode: " << error << "\n";
    return 2;
  }
  std::int64_t offset = 0;
  if (!align_path.empty()) {
    betamu::canlog::LogReadInfo played_info;
    if (!betamu::canlog::read_any_log(align_path, betamu::canlog::LogReadOptions{}, played,
                                      played_info, error)) {
      std::cerr << "betamu-decode: " << error << "\n";
      return 2;
    }
    if (!betamu::replay::align_offset(played, live, offset)) {
      std::cerr << "betamu-decode: " << log_path << ": the first frame of " << align_path
                << " is not in it\n";
      return 2;
    }
  }
  std::vector<betamu::replay::PublishedTick> ticks;
  betamu::replay::DecodeStats st;
  betamu::replay::decode_published(live, ticks, st);
  std::ofstream file;
  if (!csv_path.empty()) {
    file.open(csv_path);
    if (!file) {
      std::cerr << "betamu-decode: " << csv_path << ": cannot open for writing\n";
      return 2;
    }
  }
  std::ostream& out = csv_path.empty() ? std::cout : file;
  out << betamu::replay::decoded_csv_header() << '\n';
  for (const auto& t : ticks) out << betamu::replay::decoded_csv_row(t, offset) << '\n';
  std::size_t incomplete = 0;
  for (const auto& t : ticks) incomplete += t.complete ? 0u : 1u;
  std::cerr << "betamu-decode: frames 0x200 " << st.beta_mu_frames << ", 0x201 "
            << st.observer_state_frames << ", 0x203 " << st.friction_detail_frames << ", 0x202 "
            << st.info_frames << "; " << incomplete << " ticks without 0x201 then 0x203\n";
  if (st.info_frames > 0u) {
    char hash[16];
    std::snprintf(hash, sizeof hash, "0x%06x", static_cast<unsigned>(st.info.config_hash24));
    std::cerr << "betamu-decode: BETAMU_INFO: software " << unsigned{st.info.version_major} << "."
              << unsigned{st.info.version_minor} << "." << unsigned{st.info.version_patch}
              << ", configuration hash (low 24 bits) " << hash
              << (st.info_consistent ? "" : ", NOT the same in every frame") << "; every "
              << st.info_interval_min << ".." << st.info_interval_max << " ticks\n";
  }
  std::cerr << "betamu-decode: " << ticks.size() << " ticks, " << st.bad_crc << " bad CRC, "
            << st.bad_dlc << " bad DLC, " << st.repeated_counters << " repeated and "
            << st.skipped_counters << " skipped counters\n";
  return out ? 0 : 2;
}
