#include "betamu/hal/linux/linux_tick.hpp"

#include <errno.h>
#include <time.h>

#include "betamu/hal/linux/linux_clock.hpp"

namespace betamu::hal::linux_ {

TickStatus LinuxTick::start(std::uint64_t period_us) {
  if (period_us == 0 || period_us > kMaxTickPeriodUs) {
    started_ = false;
    return TickStatus::Invalid;
  }
  sched_ = TickSchedule{monotonic_now_us(), period_us, 0};
  started_ = true;
  return TickStatus::Ok;
}

TickStatus LinuxTick::wait(TickInfo& info) {
  if (!started_) return TickStatus::NotStarted;
  std::uint32_t missed = 0;
  const std::uint64_t k = sched_.next_index(monotonic_now_us(), missed);
  const std::uint64_t deadline = sched_.deadline(k);
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline / 1000000u);
  ts.tv_nsec = static_cast<long>((deadline % 1000000u) * 1000u);
  // TIMER_ABSTIME: returns at once when the deadline has passed already.
  const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  if (rc == EINTR) return TickStatus::Interrupted;
  if (rc != 0) return TickStatus::IoError;
  std::uint64_t woke = monotonic_now_us();
  if (woke < deadline) woke = deadline;  // clock granularity: never report an early wake
  sched_.last_index = k;
  info.index = k;
  info.deadline_us = deadline;
  info.woke_us = woke;
  info.missed = missed;
  return TickStatus::Ok;
}

}  // namespace betamu::hal::linux_
