// betamu HAL: the monotonic clock.
//
// Time is integer microseconds (uint64_t) everywhere in betamu. The clock
// starts at an arbitrary origin (boot, or 0 for a manual clock), never goes
// back and is not affected by wall-clock changes. CAN receive timestamps
// (TimedCanFrame::time_us) are on this clock.
//
// Backends (docs/hal.md): hal/linux (LinuxClock, CLOCK_MONOTONIC),
// hal/cortexm (SysTickTimebase, the ECU images) and hal/loopback (ManualClock,
// set by tests).
#pragma once

#include <cstdint>

namespace betamu::hal {

class Clock {
 public:
  /// Current time on the monotonic clock, us. Never fails, never decreases.
  virtual std::uint64_t now_us() const = 0;

 protected:
  Clock() = default;
  Clock(const Clock&) = default;
  Clock& operator=(const Clock&) = default;
  ~Clock() = default;
};

}  // namespace betamu::hal
