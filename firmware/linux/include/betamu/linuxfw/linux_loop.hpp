// The fixed-rate loop of betamu-linux: an absolute monotonic schedule (HAL
// PeriodicTick), the control task fed from and publishing to a HAL CanBus,
// wake-up latency and execution statistics. run() allocates nothing; the
// backends are chosen by the caller (SocketCAN in betamu-linux, the loopback
// bus and a manual tick in the tests).
#pragma once

#include <csignal>
#include <cstdint>
#include <cstdio>

#include "betamu/hal/can.hpp"
#include "betamu/hal/clock.hpp"
#include "betamu/hal/tick.hpp"
#include "betamu/linuxfw/latency_histogram.hpp"
#include "betamu/params.hpp"
#include "betamu/task/control_task.hpp"

namespace betamu::linuxfw {

struct LoopStatistics {
  std::uint64_t cycles = 0;             ///< ticks run
  std::uint64_t missed_deadlines = 0;   ///< deadlines skipped because the loop was late
  std::uint64_t period_dev_max_us = 0;  ///< largest |(wake_k - wake_{k-1}) - period|, us
  std::uint64_t tick_errors = 0;        ///< wait() failures other than Interrupted
  LatencyHistogram latency;             ///< wake-up time minus deadline, us
  LatencyHistogram exec;                ///< each tick's execution time (ControlTask's ExecClock), us
  /// Each tick's data age (docs/performance.md, "Data age"): the wake-up
  /// latency plus the task's data age (TickReport::data_age_us, which counts
  /// from the tick's deadline), i.e. the BETA_MU send time minus the instant
  /// its inputs describe, us; ticks without a usable input are not counted.
  LatencyHistogram data_age;
};

class LinuxLoop {
 public:
  void init(const Params& p) { task_.init(p, nullptr); }

  /// Runs until *stop becomes non-zero or, when duration_us > 0, until the
  /// deadline duration_us after the start has been run. Returns 0, or 1 when
  /// the tick failed to start.
  int run(hal::CanBus& bus, hal::PeriodicTick& tick, const hal::Clock& clock,
          const volatile std::sig_atomic_t* stop, std::uint64_t duration_us);

  /// The statistics interfaces.md asks for, human-readable.
  void print_statistics(std::FILE* out, const hal::CanBus& bus) const;

  const task::ControlTask& task() const { return task_; }
  const LoopStatistics& stats() const { return stats_; }

 private:
  task::ControlTask task_;
  LoopStatistics stats_;
};

}  // namespace betamu::linuxfw
