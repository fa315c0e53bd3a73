#include "betamu/hal/loopback/manual_tick.hpp"

namespace betamu::hal::loopback {

TickStatus ManualTick::start(std::uint64_t period_us) {
  if (period_us == 0 || period_us > kMaxTickPeriodUs) {
    started_ = false;
    return TickStatus::Invalid;
  }
  sched_ = TickSchedule{clock_.now_us(), period_us, 0};
  started_ = true;
  return TickStatus::Ok;
}

TickStatus ManualTick::wait(TickInfo& info) {
  if (!started_) return TickStatus::NotStarted;
  std::uint32_t missed = 0;
  const std::uint64_t k = sched_.next_index(clock_.now_us(), missed);
  const std::uint64_t deadline = sched_.deadline(k);
  clock_.set_us(deadline);  // no-op when the caller is already late
  sched_.last_index = k;
  info.index = k;
  info.deadline_us = deadline;
  info.woke_us = clock_.now_us();
  info.missed = missed;
  return TickStatus::Ok;
}

}  // namespace betamu::hal::loopback
