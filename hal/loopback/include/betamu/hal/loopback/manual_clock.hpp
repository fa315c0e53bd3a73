// Loopback backend: a clock that only moves when told to (tests, replay).
#pragma once

#include <cstdint>

#include "betamu/hal/clock.hpp"

namespace betamu::hal::loopback {

class ManualClock final : public Clock {
 public:
  explicit ManualClock(std::uint64_t start_us = 0) : now_us_(start_us) {}

  std::uint64_t now_us() const override { return now_us_; }

  /// Moves the clock to t_us; a time in the past is ignored (the clock is
  /// monotonic). Returns the clock's time afterwards.
  std::uint64_t set_us(std::uint64_t t_us) {
    if (t_us > now_us_) now_us_ = t_us;
    return now_us_;
  }
  /// Moves the clock forward by dt_us (saturating). Returns the new time.
  std::uint64_t advance_us(std::uint64_t dt_us) {
    now_us_ = (UINT64_MAX - now_us_ < dt_us) ? UINT64_MAX : now_us_ + dt_us;
    return now_us_;
  }

 private:
  std::uint64_t now_us_;
};

}  // namespace betamu::hal::loopback
