// Cortex-M interrupt lock: PRIMASK set for a short critical section (every
// interrupt of configurable priority held off), the previous mask returned so
// that sections nest. The one home of the PRIMASK instructions: the SysTick
// timebase (its 64-bit period count) and the bxCAN driver (its transmit
// path, shared with the transmit interrupt) both lock through it. A no-op on
// the host, whose tests run an interrupt handler and its readers in one
// thread.
#pragma once

#include <cstdint>

namespace betamu::hal::cortexm {

/// Masks interrupts (CPSID i) and returns the previous PRIMASK.
inline std::uint32_t irq_save() {
#if defined(__arm__)
  std::uint32_t primask = 0;
  __asm__ volatile("mrs %0, primask\n cpsid i" : "=r"(primask) : : "memory");
  return primask;
#else
  return 0u;
#endif
}

/// Restores the PRIMASK irq_save() returned (interrupts back on only when
/// they were on before).
inline void irq_restore(std::uint32_t primask) {
#if defined(__arm__)
  __asm__ volatile("msr primask, %0" : : "r"(primask) : "memory");
#else
  (void)primask;
#endif
}

}  // namespace betamu::hal::cortexm
