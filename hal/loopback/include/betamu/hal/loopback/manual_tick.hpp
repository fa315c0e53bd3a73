// Loopback backend: a periodic tick on a ManualClock. wait() does not sleep:
// it moves the clock to the next deadline (or leaves it where it is when the
// caller already moved it past the deadline, which then counts as lateness
// and, past further deadlines, as missed ticks, exactly like LinuxTick).
#pragma once

#include <cstdint>

#include "betamu/hal/loopback/manual_clock.hpp"
#include "betamu/hal/tick.hpp"

namespace betamu::hal::loopback {

class ManualTick final : public PeriodicTick {
 public:
  explicit ManualTick(ManualClock& clock) : clock_(clock) {}

  /// Ok; Invalid (period 0 or > kMaxTickPeriodUs).
  TickStatus start(std::uint64_t period_us) override;
  /// Ok; NotStarted. Never Interrupted.
  TickStatus wait(TickInfo& info) override;
  std::uint64_t period_us() const override { return sched_.period_us; }

 private:
  ManualClock& clock_;
  TickSchedule sched_{};
  bool started_ = false;
};

}  // namespace betamu::hal::loopback
