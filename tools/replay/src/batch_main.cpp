// betamu-batch: replays many logs, N at a time, each by the betamu-replay
// program installed beside this one (docs/batch.md).
//
//   betamu-batch --jobs N --out-dir DIR [--vehicle FILE.toml] [--csv] LOG...
//
// Writes DIR/NAME.log (the published frames), DIR/NAME.csv (with --csv) and
// DIR/summary.jsonl: one line per LOG, in the order of the arguments, with the
// log's path, the replay's exit status and its --summary-json object (null if
// it wrote none). NAME is the log's file name without its .gz, .log and .asc
// extensions; two logs with the same NAME are refused before anything runs.
// A failing log does not stop the others; the batch exits 1 if any failed,
// 2 on bad arguments.
//
// Each replay is a child process (fork/exec), so one log's crash or bad input
// cannot touch another's; the child's stderr goes to a temporary file and, for a
// failing log, its text is in the summary line ("stderr") and on our stderr.
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "betamu/json/json.hpp"
#include "betamu/version/version.hpp"

namespace {

constexpr int kExitBad = 2;      ///< bad arguments (as betamu-replay's bad input)
constexpr int kExitFailed = 1;   ///< at least one log failed

int fail(const std::string& message) {
  std::cerr << "betamu-batch: " << message << "\n";
  return kExitBad;
}

/// The log's file name without its extensions .gz, .log, .asc (any order, repeated).
std::string log_name(const std::string& path) {
  std::string n = std::filesystem::path(path).filename().string();
  for (bool changed = true; changed;) {
    changed = false;
    for (const char* ext : {".gz", ".log", ".asc"}) {
      const std::size_t l = std::strlen(ext);
      if (n.size() > l && n.compare(n.size() - l, l, ext) == 0) {
        n.resize(n.size() - l);
        changed = true;
      }
    }
  }
  return n;
}


std::string read_file(const std::string& path, bool& ok) {
  std::ifstream f(path, std::ios::binary);
  ok = static_cast<bool>(f);
  std::ostringstream s;
  if (ok) s << f.rdbuf();
  return s.str();
}

std::string self_dir() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  return std::filesystem::path(buf).parent_path().string();
}

struct Job {
  std::string log;
  std::string name;
  std::string summary_tmp;
  std::string stderr_tmp;
  int status = -1;  ///< exit status; 128+N for signal N; 127 if exec failed
};

pid_t start(const std::string& replay, const std::vector<std::string>& args, const std::string& err) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(replay.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 2);
      close(fd);
    }
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) {
      dup2(devnull, 0);
      close(devnull);
    }
    execv(replay.c_str(), argv.data());
    std::fprintf(stderr, "betamu-batch: cannot run %s: %s\n", replay.c_str(), std::strerror(errno));
    _exit(127);
  }
  return pid;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"betamu-batch: replays many logs in parallel through betamu-replay"};
  int jobs = 1;
  std::string out_dir;
  std::string vehicle;
  bool csv = false;
  std::vector<std::string> logs;
  app.add_option("--jobs,-j", jobs, "replays run at the same time (default 1)");
  app.add_option("--out-dir", out_dir, "write NAME.log, NAME.csv and summary.jsonl here (created)")
      ->required();
  app.add_option("--vehicle", vehicle, "vehicle file (TOML), passed to every replay");
  app.add_flag("--csv", csv, "also write NAME.csv (one row per tick)");
  app.add_option("LOG", logs, "CAN logs (as betamu-replay reads them; not -)")->required();
  app.footer(
      "NAME is a log's file name without .gz, .log, .asc. summary.jsonl has one line per LOG in\n"
      "argument order: {\"log\":PATH,\"name\":NAME,\"exit_status\":N,\"summary\":{...}|null,\n"
      "\"stderr\":TEXT|null}. Exit status 0 if every replay succeeded, 1 if any failed, 2 on bad\n"
      "arguments (nothing run). docs/batch.md: GNU parallel, Dask, Spark.");
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "betamu-batch")) return *rc;
  if (jobs < 1 || jobs > 1024) return fail("--jobs: " + std::to_string(jobs) + " is outside 1..1024");

  std::vector<Job> all;
  std::map<std::string, std::string> seen;  // NAME -> first log
  for (const auto& l : logs) {
    if (l == "-") return fail("standard input (-) cannot be one of a batch's logs");
    Job j;
    j.log = l;
    j.name = log_name(l);
    if (j.name.empty() || j.name == "summary") {
      return fail(l + ": its name \"" + j.name + "\" cannot be an output name");
    }
    const auto it = seen.find(j.name);
    if (it != seen.end()) {
      return fail(l + " and " + it->second + " both have the name " + j.name +
                  " (outputs would collide); rename one");
    }
    seen.emplace(j.name, l);
    all.push_back(j);
  }

  const std::string replay = self_dir() + "/betamu-replay";
  if (access(replay.c_str(), X_OK) != 0) return fail(replay + ": not found beside betamu-batch");
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return fail(out_dir + ": cannot create: " + ec.message());
  std::string tmpl = out_dir + "/.betamu-batch.XXXXXX";
  std::vector<char> tbuf(tmpl.begin(), tmpl.end());
  tbuf.push_back('\0');
  if (mkdtemp(tbuf.data()) == nullptr) return fail(out_dir + ": cannot create a temporary directory");
  const std::string tmp(tbuf.data());

  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  while (next < all.size() || !running.empty()) {
    while (next < all.size() && running.size() < static_cast<std::size_t>(jobs)) {
      Job& j = all[next];
      j.summary_tmp = tmp + "/" + std::to_string(next) + ".json";
      j.stderr_tmp = tmp + "/" + std::to_string(next) + ".err";
      std::vector<std::string> args{j.log, "--output", out_dir + "/" + j.name + ".log",
                                    "--summary-json", j.summary_tmp};
      if (csv) {
        args.push_back("--csv");
        args.push_back(out_dir + "/" + j.name + ".csv");
      }
      if (!vehicle.empty()) {
        args.push_back("--vehicle");
        args.push_back(vehicle);
      }
      const pid_t pid = start(replay, args, j.stderr_tmp);
      if (pid < 0) {
        j.status = 127;
        std::cerr << "betamu-batch: fork: " << std::strerror(errno) << "\n";
      } else {
        running.emplace(pid, next);
      }
      ++next;
    }
    if (running.empty()) continue;
    int st = 0;
    const pid_t pid = waitpid(-1, &st, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    Job& j = all[it->second];
    j.status = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : 127;
    running.erase(it);
  }

  const std::string jsonl = out_dir + "/summary.jsonl";
  std::ofstream sj(jsonl, std::ios::out | std::ios::trunc);
  int failed = 0;
  for (const Job& j : all) {
    bool have_summary = false;
    std::string summary = j.status == 0 ? read_file(j.summary_tmp, have_summary) : std::string();
    while (!summary.empty() && (summary.back() == '\n' || summary.back() == '\r')) summary.pop_back();
    if (summary.empty()) have_summary = false;
    bool have_err = false;
    const std::string err = read_file(j.stderr_tmp, have_err);
    if (j.status != 0) {
      ++failed;
      std::cerr << "betamu-batch: " << j.log << ": exit status " << j.status << "\n" << err;
    }
    sj << "{\"log\":" << betamu::json::quoted(j.log) << ",\"name\":" << betamu::json::quoted(j.name)
       << ",\"exit_status\":" << j.status << ",\"summary\":" << (have_summary ? summary : "null")
       << ",\"stderr\":" << (j.status != 0 ? betamu::json::quoted(err) : std::string("null")) << "}\n";
    std::remove(j.summary_tmp.c_str());
    std::remove(j.stderr_tmp.c_str());
  }
  std::filesystem::remove_all(tmp, ec);
  sj.flush();
  if (!sj) return fail(jsonl + ": write error");
  std::cerr << "betamu-batch: " << all.size() - static_cast<std::size_t>(failed) << " of "
            << all.size() << " log(s) replayed, " << failed << " failed; " << jsonl << "\n";
  return failed > 0 ? kExitFailed : 0;
}
