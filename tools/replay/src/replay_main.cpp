// betamu-replay: offline, deterministic replay of a candump log through the
// firmware's control task (docs/interfaces.md).
//
//   betamu-replay [--vehicle FILE.toml] [--period-ms N] [--output OUT.log]
//                 [--csv OUT.csv] [--interface NAME] [--summary-json OUT.json] LOG
//
// LOG: candump -l/-L, Vector ASC, either gzip-compressed, or "-" for standard
// input (betamu/canlog/log_reader.hpp).
//
// Streaming (docs/control-task.md, betamu-replay): a first pass reads and
// checks the whole log, a second replays it record by record and writes each
// tick's output as it goes; the memory does not grow with the log. A bad
// log, an unreadable file or a bad configuration is found before any output
// file is opened: "FILE:LINE: reason" (or "FILE: reason") on stderr, exit
// status 2 and no output at all.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "betamu/version/version.hpp"
#include "betamu/candump/candump_line.hpp"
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

/// A buffered output file (or standard output), written with write(2).
class Output {
 public:
  /// Output block size, bytes: one write(2) per block.
  static constexpr std::size_t kBlock = 1u << 16;
  ~Output() {
    if (fd_ > 1) ::close(fd_);
  }
  bool open(const std::string& path) {
    path_ = path;
    if (path.empty()) {
      fd_ = STDOUT_FILENO;
      name_ = "stdout";
    } else {
      fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
      name_ = path;
      created_ = fd_ >= 0;
    }
    buf_.resize(kBlock);
    return fd_ >= 0;
  }
  bool is_open() const { return fd_ >= 0; }
  const std::string& name() const { return name_; }
  /// Room for n bytes at the end of the buffer (flushing first if needed).
  char* reserve(std::size_t n) {
    if (len_ + n > buf_.size() && !flush()) return nullptr;
    if (n > buf_.size()) buf_.resize(n);
    return buf_.data() + len_;
  }
  void commit(std::size_t n) { len_ += n; }
  bool write(const char* s, std::size_t n) {
    char* p = reserve(n);
    if (p == nullptr) return false;
    std::memcpy(p, s, n);
    commit(n);
    return true;
  }
  bool flush() {
    std::size_t done = 0;
    while (done < len_) {
      const ssize_t w = ::write(fd_, buf_.data() + done, len_ - done);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        ok_ = false;
        return false;
      }
      done += static_cast<std::size_t>(w);
    }
    len_ = 0;
    return ok_;
  }
  bool close() {
    const bool ok = flush();
    if (fd_ > 1) {
      const bool closed = ::close(fd_) == 0;
      fd_ = -1;
      return ok && closed;
    }
    return ok;
  }
  /// Removes a file this run created (after an error).
  void discard() {
    if (fd_ > 1) ::close(fd_);
    fd_ = -1;
    if (created_) ::unlink(path_.c_str());
  }

 private:
  int fd_ = -1;
  std::string path_;
  std::string name_;
  std::vector<char> buf_;
  std::size_t len_ = 0;
  bool ok_ = true;
  bool created_ = false;
};

/// Writes each tick's sent frames (candump -L) and CSV row as it is replayed.
class WriteSink : public betamu::replay::TickSink {
 public:
  WriteSink(const std::string& output_path, const std::string& csv_path,
            const std::string& summary_path)
      : output_path_(output_path), csv_path_(csv_path), summary_path_(summary_path) {}
  Output out;
  Output csv;
  Output summary;
  std::string error;

  /// Opens every output (after the log was checked, before the first tick).
  bool begin(std::string_view iface) override {
    iface_.assign(iface.data(), iface.size());
    // "(" up to 20 digits "." 6 digits ") " IFACE " ".
    prefix_.assign(std::max<std::size_t>(kPrefixCopy, 1u + 20u + 1u + 6u + 2u + iface_.size() + 1u), '\0');
    if (!out.open(output_path_)) return fail_open(output_path_);
    if (!csv_path_.empty()) {
      if (!csv.open(csv_path_)) return fail_open(csv_path_);
      const std::string h = betamu::replay::csv_header() + "\n";
      if (!csv.write(h.data(), h.size())) return fail_write(csv);
    }
    if (!summary_path_.empty() && !summary.open(summary_path_)) return fail_open(summary_path_);
    return true;
  }

  bool on_tick(const betamu::replay::ReplayTick& tick, const betamu::hal::CanFrame* sent,
               std::size_t n) override {
    namespace candump = betamu::candump;
    if (n > 0) {
      // "(SECONDS.MICROS) IFACE " once per tick (candump::format_line_prefix;
      // prefix_ has room for any interface name), then each frame after it.
      const auto iface_len = static_cast<std::uint32_t>(iface_.size());
      const std::uint32_t plen = candump::format_line_prefix(
          tick.time_us, iface_.data(), iface_len, prefix_.data(), static_cast<std::uint32_t>(prefix_.size()));
      const std::size_t room = prefix_.size() + candump::kMaxFormattedLine + 1u;
      for (std::size_t i = 0; i < n; ++i) {
        char* p = out.reserve(room);
        if (p == nullptr) return fail_write(out);
        if (plen <= kPrefixCopy) {
          std::memcpy(p, prefix_.data(), kPrefixCopy);  // a fixed copy (prefix_ and room hold it)
        } else {
          std::memcpy(p, prefix_.data(), plen);
        }
        const std::uint32_t len =
            plen + candump::format_frame(sent[i], false, p + plen, candump::kMaxFormattedLine);
        p[len] = '\n';
        out.commit(len + 1u);
      }
    }
    if (csv.is_open()) {
      row_ = betamu::replay::csv_row(tick);
      row_ += '\n';
      if (!csv.write(row_.data(), row_.size())) return fail_write(csv);
    }
    return true;
  }

  void discard() {
    if (!output_path_.empty()) out.discard();
    csv.discard();
    summary.discard();
  }

 private:
  bool fail_open(const std::string& path) {
    error = path + ": cannot open for writing: " + std::strerror(errno);
    return false;
  }
  bool fail_write(const Output& o) {
    error = o.name() + ": write error";
    return false;
  }
  std::string output_path_, csv_path_, summary_path_;
  std::string iface_;
  /// Bytes of the prefix copied at once when it is no longer (21 + an
  /// interface name of up to 11 characters, at 10 digits of seconds): one
  /// fixed copy instead of a library call per line.
  static constexpr std::uint32_t kPrefixCopy = 32u;
  std::vector<char> prefix_;  ///< the current tick's line prefix (sized in begin)
  std::string row_;
};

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
      "Frames are delivered in file order; one stamped earlier than a frame before it is received\n"
      "at the previous frame's time (as the control task takes any late frame). Ticks every period\n"
      "from the first frame while <= the latest frame; every frame up to the first one stamped\n"
      "after a tick is delivered before it. A jump of more than 60 s between consecutive frames\n"
      "(either way) is replayed as a restart: no ticks inside it, the grid restarts at the next\n"
      "frame, the inputs count as missing across it (the observer is re-initialised), and a line\n"
      "on stderr names it. The log is read twice (checked first: a bad log writes nothing).");
  app.add_option("--vehicle", vehicle, "vehicle file (TOML)");
  app.add_option("--period-ms", period_ms, "control period, ms (default: the vehicle file's, else 10)");
  app.add_option("--output", output, "write the published frames here (candump -L) instead of stdout");
  app.add_option("--csv", csv, "write one row per tick here");
  app.add_flag("--no-linear", no_linear, "do not run the linear baseline (beta_linear = 0 in --csv; without --csv it never runs)");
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

  betamu::canlog::LogReadOptions read_opt;
  read_opt.interface = interface;
  betamu::canlog::LogReader reader;
  if (!reader.open(log_path, read_opt)) return fail(reader.error());

  // The linear shadow's beta is only in the CSV: without --csv it is not run.
  if (csv.empty()) opt.linear_baseline = false;
  WriteSink sink(output, csv, summary_json);
  betamu::replay::ReplayResult result;
  // The log is parsed once: the second pass reads the first's records back.
  betamu::replay::SpooledSource spooled(reader);
  if (!betamu::replay::replay_stream(spooled, opt, &sink, result, error)) {
    sink.discard();
    if (!reader.error().empty()) return fail(reader.error());
    if (!sink.error.empty()) return fail(sink.error);
    return fail((log_path == "-" ? std::string("<stdin>") : log_path) + ": " + error);
  }
  if (!sink.out.close()) {
    sink.discard();
    return fail(sink.out.name() + ": write error");
  }
  if (sink.csv.is_open() && !sink.csv.close()) {
    sink.discard();
    return fail(csv + ": write error");
  }
  const betamu::canlog::LogReadInfo read_info = reader.info();
  betamu::replay::SummaryContext summary_ctx;
  summary_ctx.version = betamu::version::kVersion;
  summary_ctx.git_revision = betamu::version::kGitRevision;
  summary_ctx.log_path = log_path;
  summary_ctx.interface = interface;
  summary_ctx.other_events = read_info.other_events;
  if (sink.summary.is_open()) {
    const std::string j = betamu::replay::summary_json(result, opt.params, summary_ctx) + "\n";
    if (!sink.summary.write(j.data(), j.size()) || !sink.summary.close()) {
      return fail(summary_json + ": write error");
    }
  }
  if (read_info.other_events > 0) {
    std::cerr << "betamu-replay: skipped " << read_info.other_events
              << " ASC event line(s) that are not frames\n";
  }
  for (const auto& g : result.gaps) {
    const bool back = g.first_after_us < g.last_before_us;
    std::cerr << "betamu-replay: " << log_path << (back ? ": jump back of " : ": gap of ")
              << betamu::replay::format_time_s(back ? g.last_before_us - g.first_after_us
                                                    : g.first_after_us - g.last_before_us)
              << " s between frames at " << betamu::replay::format_time_s(g.last_before_us)
              << " and " << betamu::replay::format_time_s(g.first_after_us)
              << ": replayed as a restart (no ticks inside, observer re-initialised)\n";
  }
  if (result.late_frames > 0) {
    std::cerr << "betamu-replay: " << result.late_frames
              << " frame(s) stamped earlier than a frame before them: delivered in file order, "
                 "received at the previous frame's time\n";
  }
  if (result.skipped_fd > 0 || result.skipped_error > 0) {
    std::cerr << "betamu-replay: skipped " << result.skipped_fd << " CAN FD frame(s) and "
              << result.skipped_error << " error frame(s)\n";
  }
  std::cerr << betamu::replay::summary_text(result, opt.params, summary_ctx);
  return 0;
}
