// betamu HAL: the periodic tick of the fixed-rate control task.
//
// Absolute schedule, no drift: after start(period) at time t0, tick k
// (k = 1, 2, ...) is due at t0 + k * period. wait() returns at (or as soon as
// possible after) the next due deadline. A tick is never run twice and
// lateness never shifts the grid: when wait() is entered after one or more
// further deadlines have already passed, those ticks are skipped (counted in
// TickInfo::missed) and the next deadline stays on the grid.
//
// Backends (docs/hal.md): hal/linux (LinuxTick: clock_nanosleep TIMER_ABSTIME
// on CLOCK_MONOTONIC), hal/cortexm (SysTickTimebase: the SysTick interrupt,
// WFI in between) and hal/loopback (ManualTick: advances a ManualClock to each
// deadline, for deterministic tests and replay). What a loop does after each
// wait is the same everywhere: task::run_tick (firmware/task/tick_loop.hpp).
#pragma once

#include <cstdint>

namespace betamu::hal {

enum class TickStatus : std::int8_t {
  Ok = 0,       ///< a deadline was reached; TickInfo filled
  Interrupted,  ///< a signal interrupted the wait (Linux EINTR); no tick consumed; call wait() again
  NotStarted,   ///< start() was not called (or failed)
  Invalid,      ///< start(): period 0 or above kMaxTickPeriodUs
  IoError,      ///< the OS failed the sleep
};

constexpr const char* to_string(TickStatus s) {
  switch (s) {
    case TickStatus::Ok: return "ok";
    case TickStatus::Interrupted: return "interrupted";
    case TickStatus::NotStarted: return "not-started";
    case TickStatus::Invalid: return "invalid";
    case TickStatus::IoError: return "io-error";
  }
  return "?";
}

/// Longest period start() accepts, us (1 hour).
inline constexpr std::uint64_t kMaxTickPeriodUs = 3600ull * 1000000ull;

/// What one wait() returned.
struct TickInfo {
  std::uint64_t index = 0;        ///< k of the deadline reached (1 for the first)
  std::uint64_t deadline_us = 0;  ///< t0 + k * period, us (monotonic clock)
  std::uint64_t woke_us = 0;      ///< clock time when wait() returned, us (>= deadline_us)
  std::uint32_t missed = 0;       ///< deadlines skipped before this one (the caller was late)
};

class PeriodicTick {
 public:
  /// Starts the schedule at now: t0 = now, first deadline t0 + period_us.
  /// Calling it again restarts the schedule.
  /// Returns Ok; Invalid (period_us == 0 or > kMaxTickPeriodUs).
  virtual TickStatus start(std::uint64_t period_us) = 0;

  /// Sleeps until the next deadline and fills info.
  /// Returns Ok; Interrupted (signal; info unchanged, schedule unchanged);
  /// NotStarted; IoError.
  virtual TickStatus wait(TickInfo& info) = 0;

  /// The period given to start(), us (0 before).
  virtual std::uint64_t period_us() const = 0;

 protected:
  PeriodicTick() = default;
  PeriodicTick(const PeriodicTick&) = default;
  PeriodicTick& operator=(const PeriodicTick&) = default;
  ~PeriodicTick() = default;
};

/// The schedule arithmetic shared by every backend (no OS calls): given the
/// start time, period, the index of the last deadline returned and the current
/// time, the deadline wait() must sleep to. Exposed for tests and backends.
struct TickSchedule {
  std::uint64_t t0_us = 0;
  std::uint64_t period_us = 0;
  std::uint64_t last_index = 0;  ///< index of the last deadline returned (0: none yet)

  /// Deadline of tick k, us.
  constexpr std::uint64_t deadline(std::uint64_t k) const { return t0_us + k * period_us; }

  /// Next tick to wait for, when wait() is entered at now_us: last_index + 1,
  /// or, when later deadlines have already passed, the latest passed one (the
  /// ones in between are missed).
  constexpr std::uint64_t next_index(std::uint64_t now_us, std::uint32_t& missed) const {
    std::uint64_t k = last_index + 1;
    missed = 0;
    if (period_us != 0 && now_us >= deadline(k + 1)) {
      const std::uint64_t latest = (now_us - t0_us) / period_us;  // latest passed deadline
      const std::uint64_t skipped = latest - k;
      missed = skipped > 0xFFFFFFFFull ? 0xFFFFFFFFu : static_cast<std::uint32_t>(skipped);
      k = latest;
    }
    return k;
  }
};

}  // namespace betamu::hal
