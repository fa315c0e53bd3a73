#include "betamu/hal/cortexm/systick_timebase.hpp"

#include "betamu/hal/cortexm/irq_lock.hpp"

namespace betamu::hal::cortexm {

namespace {

constexpr std::uint32_t kIcsrPendstset = 1u << 26;
constexpr std::uint32_t kCsrEnable = 1u << 0;
constexpr std::uint32_t kCsrTickint = 1u << 1;
constexpr std::uint32_t kCsrClksource = 1u << 2;  // processor clock

}  // namespace

void SysTickTimebase::store_periods(std::uint64_t p) {
  const std::uint32_t saved = irq_save();
  periods_hi_.store(static_cast<std::uint32_t>(p >> 32), std::memory_order_relaxed);
  periods_lo_.store(static_cast<std::uint32_t>(p), std::memory_order_release);
  irq_restore(saved);
}

void SysTickTimebase::on_irq() {
  // The only writer. Masked, so that a higher-priority reader (the CAN
  // receive interrupt) never sees the carry half done.
  const std::uint32_t saved = irq_save();
  const std::uint32_t lo = periods_lo_.load(std::memory_order_relaxed) + 1u;
  if (lo == 0u) {
    periods_hi_.store(periods_hi_.load(std::memory_order_relaxed) + 1u, std::memory_order_relaxed);
  }
  periods_lo_.store(lo, std::memory_order_release);
  irq_restore(saved);
}

std::uint64_t SysTickTimebase::periods() const {
  // Two readings that agree are one value: an update between the reads of a
  // reading changes its low word (+1 each period), so a torn reading never
  // equals the reading after it. Bounded: an update comes once per period and
  // a reading takes far less; after the bound the last reading is taken (it
  // can only be torn if updates come faster than every few instructions).
  std::uint32_t lo = periods_lo_.load(std::memory_order_acquire);
  std::uint32_t hi = periods_hi_.load(std::memory_order_acquire);
  for (int attempt = 0; attempt < 4; ++attempt) {
    const std::uint32_t lo2 = periods_lo_.load(std::memory_order_acquire);
    const std::uint32_t hi2 = periods_hi_.load(std::memory_order_acquire);
    if (lo2 == lo && hi2 == hi) break;
    lo = lo2;
    hi = hi2;
  }
  return (static_cast<std::uint64_t>(hi) << 32) | lo;
}

TickStatus SysTickTimebase::start(std::uint64_t period_us) {
  if (period_us == 0u || counts_per_us_ == 0u) return TickStatus::Invalid;
  const std::uint64_t counts = period_us * counts_per_us_;
  if (counts > 0x01000000u) return TickStatus::Invalid;
  SysTickRegisters& st = *st_;
  st.CSR = 0u;
  reload_ = static_cast<std::uint32_t>(counts - 1u);
  period_us_ = period_us;
  last_index_ = 0u;
  store_periods(0u);
  st.RVR = reload_;
  st.CVR = 0u;  // any write clears the counter; it reloads on the next clock
  *icsr_ = 1u << 25;  // PENDSTCLR: no stale SysTick request
  st.CSR = kCsrEnable | kCsrTickint | kCsrClksource;
  return TickStatus::Ok;
}

std::uint64_t SysTickTimebase::now_counts() const {
  if (period_us_ == 0u) return 0u;
  const SysTickRegisters& st = *st_;
  // Bounded retry: the interrupt can run between the reads at most once per
  // period, and these reads take far less than a period.
  std::uint64_t p = 0;
  std::uint32_t v1 = 0;
  std::uint32_t v2 = 0;
  bool pending = false;
  for (int attempt = 0; attempt < 4; ++attempt) {
    p = periods();
    v1 = st.CVR;
    pending = (*icsr_ & kIcsrPendstset) != 0u;
    v2 = st.CVR;
    if (periods() == p) break;
  }
  // 64-bit products: p * len overflows after 2^64 / 2^24 periods at the
  // longest reload (over 55,000 years at 100 ms), never in service.
  const std::uint64_t len = static_cast<std::uint64_t>(reload_) + 1u;
  // Not pending when ICSR was read: v1 was taken before any unserved wrap.
  // Pending: the wrap happened before the ICSR read, so before v2.
  if (pending) return (p + 1u) * len + (reload_ - v2);
  return p * len + (reload_ - v1);
}

std::uint64_t SysTickTimebase::now_us() const { return now_counts() / counts_per_us_; }

TickStatus SysTickTimebase::wait(TickInfo& info) {
  if (period_us_ == 0u) return TickStatus::NotStarted;
  std::uint64_t p = periods();
  // Sleeps until the next interrupt; SysTick interrupts once per period, so
  // this loop runs at most (other interrupts + 1) times per period.
  while (p <= last_index_) {
#if defined(__arm__)
    __asm__ volatile("wfi" ::: "memory");
#endif
    p = periods();
  }
  const std::uint64_t missed = p - last_index_ - 1u;
  info.missed = missed > 0xFFFFFFFFull ? 0xFFFFFFFFu : static_cast<std::uint32_t>(missed);
  info.index = p;
  info.deadline_us = p * period_us_;
  info.woke_us = now_us();
  if (info.woke_us < info.deadline_us) info.woke_us = info.deadline_us;
  last_index_ = p;
  return TickStatus::Ok;
}

}  // namespace betamu::hal::cortexm
