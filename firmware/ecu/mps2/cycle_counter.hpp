// Cost measurement with the Cortex-M SysTick timer, polled (24-bit down
// counter on the processor clock, no interrupt). Under QEMU with
// `-icount shift=0` every instruction advances virtual time by 1 ns, so a
// SysTick count is a deterministic instruction count; calibrate() measures
// how many instructions one tick is with a loop of known length.
#pragma once

#include <cstdint>

namespace betamu::ecu {

class CycleCounter {
 public:
  /// Starts SysTick free-running from 0xFFFFFF on the processor clock.
  static void start();
  /// Current counter value (counts down).
  static std::uint32_t now();
  /// Ticks elapsed from `earlier` to `later` (one wrap of the 24-bit counter
  /// at most, i.e. the measured code must be shorter than 2^24 ticks).
  static std::uint32_t elapsed(std::uint32_t earlier, std::uint32_t later) {
    return (earlier - later) & 0x00FFFFFFu;
  }
  /// Instructions per tick times 1000, measured on a loop of 2 * 100000
  /// instructions (subs + bne). Meaningful under `-icount` only.
  static std::uint32_t calibrate_milli_insns_per_tick();
};

}  // namespace betamu::ecu
