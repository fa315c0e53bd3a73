// The SysTick timer of a Cortex-M core as the ECU's monotonic clock and
// periodic tick (hal/clock.hpp, hal/tick.hpp): SysTick interrupts once per
// control period (reload = core_hz / 1e6 * period_us - 1, at most 2^24 - 1:
// 99.8 ms at 168 MHz); the interrupt counts periods; now_us() adds the
// counter's progress within the current period. wait() sleeps (WFI) until
// the interrupt has counted a period the caller has not seen yet; periods
// that passed meanwhile are missed ticks, as the interface specifies.
//
// Time 0 is start(). Before start(), now_us() is 0 and wait() NotStarted.
// Interrupt-safe: now_us() may be called from any interrupt (the CAN receive
// interrupt stamps frames with it), including while the SysTick interrupt is
// pending and not yet served (SCB ICSR.PENDSTSET is taken into account).
//
// The period count is 64 bits (2^32 periods are only 49.7 days at 1 ms):
// Cortex-M4 has no 64-bit atomic store, so it is two 32-bit words. The
// interrupt is the only writer and updates both with interrupts masked
// (PRIMASK), so a reader in a higher-priority handler (CAN receive) never
// sees half an update; any other reader reads low, high, low, high until two
// readings agree (an update between them changes the low word, so agreeing
// readings are one consistent value; at most a few retries, since updates
// come once per period).
#pragma once

#include <atomic>
#include <cstdint>

#include "betamu/hal/clock.hpp"
#include "betamu/hal/tick.hpp"

namespace betamu::hal::cortexm {

/// SysTick registers (ARMv7-M ARM B3.3), at 0xE000E010.
struct SysTickRegisters {
  volatile std::uint32_t CSR;    ///< control and status: ENABLE 0, TICKINT 1, CLKSOURCE 2, COUNTFLAG 16
  volatile std::uint32_t RVR;    ///< reload value (24 bits)
  volatile std::uint32_t CVR;    ///< current value (counts down)
  volatile std::uint32_t CALIB;  ///< calibration
};
inline constexpr std::uintptr_t kSysTickBase = 0xE000E010u;
inline constexpr std::uintptr_t kScbIcsr = 0xE000ED04u;   ///< PENDSTSET is bit 26
inline constexpr std::uintptr_t kScbShpr3 = 0xE000ED20u;  ///< SysTick priority in bits 31:24

class SysTickTimebase final : public Clock, public PeriodicTick {
 public:
  /// core_hz: the processor clock SysTick counts (a whole number of MHz).
  /// regs/icsr: the SysTick block and SCB ICSR (injectable for host tests).
  explicit SysTickTimebase(std::uint32_t core_hz,
                           SysTickRegisters* regs = reinterpret_cast<SysTickRegisters*>(kSysTickBase),
                           volatile std::uint32_t* icsr =
                               reinterpret_cast<volatile std::uint32_t*>(kScbIcsr))
      : counts_per_us_(core_hz / 1000000u), st_(regs), icsr_(icsr) {}

  /// Starts SysTick with its interrupt at period_us. Invalid when the period
  /// does not fit the 24-bit reload, is 0, or the clock is below 1 MHz.
  TickStatus start(std::uint64_t period_us) override;
  TickStatus wait(TickInfo& info) override;
  std::uint64_t period_us() const override { return period_us_; }
  std::uint64_t now_us() const override;

  /// SysTick_Handler calls this.
  void on_irq();

  /// Periods counted by the interrupt since start().
  std::uint64_t periods() const;
  /// Host tests of long uptimes: continues as though `periods` periods had
  /// passed since start() and wait() had returned the last of them.
  void preset_periods(std::uint64_t periods) {
    store_periods(periods);
    last_index_ = periods;
  }
  /// SysTick counts per us (the core clock in MHz).
  std::uint32_t counts_per_us() const { return counts_per_us_; }
  /// Processor clock counts since start() (for cost measurement).
  std::uint64_t now_counts() const;

 private:
  std::uint32_t counts_per_us_;
  SysTickRegisters* st_;
  volatile std::uint32_t* icsr_;
  std::uint32_t reload_ = 0;
  std::uint64_t period_us_ = 0;
  std::uint64_t last_index_ = 0;
  // The 64-bit period count as two words (see the top of this file).
  std::atomic<std::uint32_t> periods_lo_{0u};
  std::atomic<std::uint32_t> periods_hi_{0u};
  void store_periods(std::uint64_t p);
};

}  // namespace betamu::hal::cortexm
