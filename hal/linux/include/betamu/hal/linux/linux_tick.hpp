// Linux HAL backend: the periodic tick. Sleeps with
// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) to the absolute deadline
// t0 + k * period (hal/tick.hpp), so the schedule never drifts, whatever the
// work time or the sleep's wake-up latency.
#pragma once

#include <cstdint>

#include "betamu/hal/tick.hpp"

namespace betamu::hal::linux_ {

class LinuxTick final : public PeriodicTick {
 public:
  /// Ok; Invalid (period 0 or > kMaxTickPeriodUs).
  TickStatus start(std::uint64_t period_us) override;
  /// Ok; Interrupted (a signal arrived: EINTR; the same deadline is waited
  /// for by the next call); NotStarted; IoError (clock_nanosleep failed).
  TickStatus wait(TickInfo& info) override;
  std::uint64_t period_us() const override { return sched_.period_us; }

 private:
  TickSchedule sched_{};
  bool started_ = false;
};

}  // namespace betamu::hal::linux_
