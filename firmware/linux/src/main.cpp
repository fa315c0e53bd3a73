// betamu-linux: the firmware on Linux (docs/interfaces.md).
//
//   betamu-linux [--vehicle FILE.toml] [--can IFACE] [--period-ms N]
//                [--duration SECONDS] [--rt]
//
// A vehicle file, option or interface name that is not usable (an interface
// that does not exist included) exits 2 with a message, before any tick.
// Start-up (arguments, vehicle file, socket, scheduling) may use host
// libraries; the loop (LinuxLoop::run) allocates nothing. SIGINT, SIGTERM or
// the end of --duration stop it cleanly (exit 0) after the statistics.
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cinttypes>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "betamu/version/version.hpp"
#include "betamu/config/loader.hpp"
#include "betamu/hal/linux/linux_clock.hpp"
#include "betamu/hal/linux/linux_tick.hpp"
#include "betamu/linuxfw/linux_loop.hpp"
#include "betamu/params_hash.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/frame_table.hpp"
#include "betamu/drivers/socketcan.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;

extern "C" void on_signal(int) { g_stop = 1; }

void install_signals() {
  struct sigaction sa;
  std::memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the tick's sleep returns EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

void request_realtime() {
  sched_param sp;
  std::memset(&sp, 0, sizeof sp);
  sp.sched_priority = 80;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
    std::fprintf(stderr, "betamu-linux: --rt: SCHED_FIFO not allowed (%s); going on without it\n",
                 std::strerror(errno));
  } else {
    std::fprintf(stderr, "betamu-linux: --rt: SCHED_FIFO priority %d\n", sp.sched_priority);
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    std::fprintf(stderr, "betamu-linux: --rt: mlockall not allowed (%s); going on without it\n",
                 std::strerror(errno));
  } else {
    std::fprintf(stderr, "betamu-linux: --rt: memory locked\n");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"betamu-linux: the betamu firmware on SocketCAN"};
  std::string vehicle = betamu::config::default_vehicle_path();
  std::string iface = "vcan0";
  int period_ms = 0;
  double duration_s = 0.0;
  bool rt = false;
  app.add_option("--vehicle", vehicle, "vehicle file (TOML)");
  app.add_option("--can", iface, "SocketCAN interface (default vcan0)");
  app.add_option("--period-ms", period_ms, "control period, ms (default: the vehicle file's)");
  app.add_option("--duration", duration_s, "stop after this many seconds (default: run until a signal)");
  app.add_flag("--rt", rt, "SCHED_FIFO and locked memory, where allowed");
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "betamu-linux")) return *rc;

  betamu::Params params;
  std::string error;
  if (!betamu::config::load_vehicle_file(vehicle, params, error)) {
    std::fprintf(stderr, "betamu-linux: %s\n", error.c_str());
    return betamu::config::kExitBadInput;
  }
  if (app.count("--period-ms") > 0) {
    if (period_ms < 1 || period_ms > 100) {
      std::fprintf(stderr, "betamu-linux: --period-ms: %d is outside 1..100\n", period_ms);
      return betamu::config::kExitBadInput;
    }
    params.observer.period_ms = static_cast<std::uint32_t>(period_ms);
  }
  if (!(duration_s >= 0.0) || duration_s > 1.0e6) {
    std::fprintf(stderr, "betamu-linux: --duration: must be between 0 and 1e6 s\n");
    return betamu::config::kExitBadInput;
  }
  const auto duration_us = static_cast<std::uint64_t>(duration_s * 1.0e6 + 0.5);

  install_signals();
  if (rt) request_realtime();

  betamu::drivers::SocketCanConfig can_config;
  if (!betamu::drivers::set_ifname(can_config, iface.c_str())) {
    std::fprintf(stderr, "betamu-linux: --can: '%s' is not an interface name (1..15 characters)\n",
                 iface.c_str());
    return betamu::config::kExitBadInput;
  }
  betamu::drivers::SocketCan bus(can_config);
  const betamu::hal::CanStatus open_status = bus.open();
  if (open_status == betamu::hal::CanStatus::Down && bus.last_errno() == ENODEV) {
    // No interface of that name (SIOCGIFINDEX: ENODEV, as the kernel and the
    // vcan shim say for a name they do not have): a bad command line, not a
    // link that may come up. An interface that exists but is down is waited for.
    std::fprintf(stderr, "betamu-linux: --can: %s: no such CAN interface (%s)\n", iface.c_str(),
                 std::strerror(ENODEV));
    return betamu::config::kExitBadInput;
  }
  if (open_status == betamu::hal::CanStatus::Down) {
    std::fprintf(stderr, "betamu-linux: %s is down or missing; waiting for it\n", iface.c_str());
  } else if (open_status != betamu::hal::CanStatus::Ok) {
    std::fprintf(stderr, "betamu-linux: cannot open %s: %s (%s)\n", iface.c_str(),
                 betamu::hal::to_string(open_status), std::strerror(bus.last_errno()));
    return 1;
  }
  // The frame table's input frames only (kernel CAN_RAW_FILTER).
  betamu::hal::CanFilter filters[betamu::protocol::kRxMsgCount];
  if (!betamu::protocol::make_rx_filters(betamu::protocol::kRxFrames, filters) ||
      bus.set_filters(filters, betamu::protocol::kRxMsgCount) != betamu::hal::CanStatus::Ok) {
    std::fprintf(stderr, "betamu-linux: cannot set the receive filters on %s\n", iface.c_str());
    return 1;
  }

  auto loop = std::make_unique<betamu::linuxfw::LinuxLoop>();
  loop->init(params);
  betamu::hal::linux_::LinuxTick tick;
  betamu::hal::linux_::LinuxClock clock;
  std::fprintf(stderr, "betamu-linux: %s on %s, period %u ms%s\n", params.name, iface.c_str(),
               params.observer.period_ms, duration_us > 0 ? "" : ", until SIGINT/SIGTERM");
  std::fprintf(stderr, "betamu-linux: %s, configuration hash %s 0x%016" PRIx64 "\n",
               betamu::version::version_line("betamu-linux").c_str(), betamu::kConfigHashAlgorithm,
               betamu::config_hash(params));
  const int rc = loop->run(bus, tick, clock, &g_stop, duration_us);
  loop->print_statistics(stdout, bus);
  std::printf("  software: %s; configuration hash %s 0x%016" PRIx64 "\n",
              betamu::version::version_line("betamu-linux").c_str(), betamu::kConfigHashAlgorithm,
              betamu::config_hash(params));
  std::fflush(stdout);
  bus.close();
  if (rc != 0) {
    std::fprintf(stderr, "betamu-linux: the periodic tick failed\n");
    return 1;
  }
  return 0;
}
