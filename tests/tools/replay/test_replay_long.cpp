// One hour of log time through betamu-replay (the streaming replay,
// docs/control-task.md): exactly one BETA_MU per period, at t0 + k * period
// for every k and nothing else, and the peak resident memory of the one-hour
// log at most 1.10 times that of a ten-minute log (the replay's memory does
// not grow with the log). The logs are the simulator's fig5_const_steer_accel
// (28 s, 1,200 frames per second) repeated back to back, each copy shifted by
// a whole number of periods so that the tick grid runs on through them. The
// replay runs as a child process; its peak RSS is the kernel's (wait4's
// ru_maxrss), which counts pages, not time, so the bound is deterministic.
// Label slow (about 30 s of CPU in the Debug build; minutes of wall time on a
// loaded machine).
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "betamu/canlog/candump_log.hpp"

#include <CppUTest/TestHarness.h>

#if defined(__SANITIZE_ADDRESS__)
// The child's peak RSS (wait4's ru_maxrss) includes this process's resident
// pages, which the fork copies before the exec; under AddressSanitizer this
// process's freed blocks would stay resident in its quarantine as the logs
// are written, so it runs without one, as the child does (below).
extern "C" const char* __asan_default_options() {
  return "quarantine_size_mb=0:thread_local_quarantine_size_kb=0";
}
#endif

namespace {

const std::string kBin = std::string(BETAMU_BINARY_DIR) + "/bin/";
const std::string kTmp = std::string(BETAMU_BINARY_DIR) + "/tests/replay-long-tmp";
constexpr std::uint64_t kPeriodUs = 10000;  // the default vehicle's observer.period_ms

/// Runs argv; returns the exit status and the child's peak RSS in kB.
int run_child(const std::vector<std::string>& argv, long& max_rss_kb) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The replay's summary on stderr is not needed here.
    const int devnull = ::open("/dev/null", O_WRONLY);
    if (devnull >= 0) ::dup2(devnull, 2);
#if defined(__SANITIZE_ADDRESS__)
    // Under AddressSanitizer (the host-asan preset) freed blocks stay resident
    // in its quarantine (up to 256 MB) instead of being reused, so the RSS of
    // a replay that allocates and frees per tick grows with the log although
    // the program's own memory does not (measured in host-asan: 1 h / 10 min
    // = 5.09 with the quarantines of both processes, 1.014 without). The
    // child runs without it; every other ASan check stays on.
    {
      const char* prev = std::getenv("ASAN_OPTIONS");
      std::string opts = prev != nullptr ? std::string(prev) + ":" : std::string();
      opts += "quarantine_size_mb=0:thread_local_quarantine_size_kb=0";
      ::setenv("ASAN_OPTIONS", opts.c_str(), 1);
    }
#endif
    ::execv(args[0], args.data());
    std::_Exit(127);
  }
  int status = 0;
  struct rusage ru {};
  if (pid < 0 || ::wait4(pid, &status, 0, &ru) != pid) return -1;
  max_rss_kb = ru.ru_maxrss;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// `copies` copies of log back to back, copy c shifted by c * shift_us.
void write_copies(const std::vector<betamu::canlog::LogRecord>& log, unsigned copies,
                  std::uint64_t shift_us, const std::string& path) {
  std::ofstream o(path, std::ios::binary | std::ios::trunc);
  betamu::canlog::LogRecord r;
  for (unsigned c = 0; c < copies; ++c) {
    for (const auto& rec : log) {
      r = rec;
      r.time_us += c * shift_us;
      o << betamu::canlog::format_line(r) << '\n';
    }
  }
}

struct Published {
  std::uint64_t beta_mu = 0;      ///< BETA_MU lines
  std::uint64_t off_grid = 0;     ///< BETA_MU lines not at t0 + (their index) * period
  std::uint64_t other = 0;        ///< other lines
};

Published read_published(const std::string& path, std::uint64_t t0) {
  Published p;
  std::ifstream in(path);
  std::string line;
  betamu::canlog::LogRecord r;
  bool is_record = false;
  std::string reason;
  while (std::getline(in, line)) {
    if (!betamu::canlog::parse_line(line, r, is_record, reason) || !is_record) {
      ++p.other;
      continue;
    }
    if (r.frame.id != 0x200u) continue;
    if (r.time_us != t0 + p.beta_mu * kPeriodUs) ++p.off_grid;
    ++p.beta_mu;
  }
  return p;
}

}  // namespace

TEST_GROUP(replay_long){};

TEST(replay_long, one_hour_one_beta_mu_per_period_and_memory_flat) {
  ::mkdir(kTmp.c_str(), 0755);
  const std::string base = kTmp + "/fig5.log";
  long rss = 0;
  LONGS_EQUAL(0, run_child({kBin + "betamu-sim", "fig5_const_steer_accel", "--log", base}, rss));
  std::vector<betamu::canlog::LogRecord> log;
  std::string error;
  CHECK_TEXT(betamu::canlog::read_log(base, log, error), error.c_str());
  CHECK(log.size() > 1000u);
  const std::uint64_t t0 = log.front().time_us;
  const std::uint64_t span = log.back().time_us - t0;
  // A whole number of periods, at least one period more than the span.
  const std::uint64_t shift = (span / kPeriodUs + 1u) * kPeriodUs;
  const unsigned hour_copies = static_cast<unsigned>((3600000000u + shift - 1u) / shift);
  const unsigned ten_copies = static_cast<unsigned>((600000000u + shift - 1u) / shift);

  struct Case {
    const char* name;
    unsigned copies;
    long rss_kb;
  } cases[] = {{"10min", ten_copies, 0}, {"1h", hour_copies, 0}};
  for (Case& c : cases) {
    const std::string in = kTmp + "/" + c.name + ".log";
    const std::string out = kTmp + "/" + c.name + "-out.log";
    write_copies(log, c.copies, shift, in);
    LONGS_EQUAL(0, run_child({kBin + "betamu-replay", in, "--output", out}, c.rss_kb));
    const std::uint64_t t_last = log.back().time_us + (c.copies - 1u) * shift;
    const std::uint64_t ticks = (t_last - t0) / kPeriodUs + 1u;
    const Published p = read_published(out, t0);
    std::printf("\nreplay_long %s: %u copies, %.1f s of log, %llu ticks, %llu BETA_MU, peak RSS %ld kB\n",
                c.name, c.copies, static_cast<double>(t_last - t0) / 1e6,
                static_cast<unsigned long long>(ticks), static_cast<unsigned long long>(p.beta_mu),
                c.rss_kb);
    UNSIGNED_LONGLONGS_EQUAL(ticks, p.beta_mu);
    UNSIGNED_LONGLONGS_EQUAL(0, p.off_grid);
    UNSIGNED_LONGLONGS_EQUAL(0, p.other);
    std::remove(in.c_str());
    std::remove(out.c_str());
  }
  CHECK(cases[1].copies * shift >= 3600000000u);
  std::printf("replay_long: peak RSS 1 h / 10 min = %.3f\n",
              static_cast<double>(cases[1].rss_kb) / static_cast<double>(cases[0].rss_kb));
  CHECK_TEXT(static_cast<double>(cases[1].rss_kb) <= 1.10 * static_cast<double>(cases[0].rss_kb),
             (std::to_string(cases[1].rss_kb) + " kB vs " + std::to_string(cases[0].rss_kb) + " kB").c_str());
  std::remove(base.c_str());
}
