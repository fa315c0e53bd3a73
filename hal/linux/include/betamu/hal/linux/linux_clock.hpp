// Linux HAL backend: the monotonic clock (CLOCK_MONOTONIC, us since boot).
#pragma once

#include <cstdint>

#include "betamu/hal/clock.hpp"

namespace betamu::hal::linux_ {

/// CLOCK_MONOTONIC now, us. The same clock as LinuxClock::now_us(), usable
/// without an object (drivers stamp frames with it).
std::uint64_t monotonic_now_us();

class LinuxClock final : public Clock {
 public:
  std::uint64_t now_us() const override { return monotonic_now_us(); }
};

}  // namespace betamu::hal::linux_
