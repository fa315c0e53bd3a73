#include "betamu/hal/cortexm/systick_timebase.hpp"

namespace betamu::hal::cortexm {

namespace {

constexpr std::uint32_t kIcsrPendstset = 1u << 26;
constexpr std::uint32_t kCsrEnable = 1u << 0;
constexpr std::uint32_t kCsrTickint = 1u << 1;
constexpr std::uint32_t kCsrClksource = 1u << 2;  // processor clock

}  // namespace

TickStatus SysTickTimebase::start(std::uint64_t period_us) {
  if (period_us == 0u || counts_per_us_ == 0u) return TickStatus::Invalid;
  const std::uint64_t counts = period_us * counts_per_us_;
  if (counts > 0x01000000u) return TickStatus::Invalid;
  SysTickRegisters& st = *st_;
  st.CSR = 0u;
  reload_ = static_cast<std::uint32_t>(counts - 1u);
  period_us_ = period_us;
  last_index_ = 0u;
  periods_.store(0u, std::memory_order_relaxed);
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
  std::uint32_t p = 0;
  std::uint32_t v1 = 0;
  std::uint32_t v2 = 0;
  bool pending = false;
  for (int attempt = 0; attempt < 4; ++attempt) {
    p = periods_.load(std::memory_order_acquire);
    v1 = st.CVR;
    pending = (*icsr_ & kIcsrPendstset) != 0u;
    v2 = st.CVR;
    if (periods_.load(std::memory_order_acquire) == p) break;
  }
  const std::uint64_t len = static_cast<std::uint64_t>(reload_) + 1u;
  // Not pending when ICSR was read: v1 was taken before any unserved wrap.
  // Pending: the wrap happened before the ICSR read, so before v2.
  if (pending) return (static_cast<std::uint64_t>(p) + 1u) * len + (reload_ - v2);
  return static_cast<std::uint64_t>(p) * len + (reload_ - v1);
}

std::uint64_t SysTickTimebase::now_us() const { return now_counts() / counts_per_us_; }

TickStatus SysTickTimebase::wait(TickInfo& info) {
  if (period_us_ == 0u) return TickStatus::NotStarted;
  std::uint32_t p = periods_.load(std::memory_order_acquire);
  // Sleeps until the next interrupt; SysTick interrupts once per period, so
  // this loop runs at most (other interrupts + 1) times per period.
  while (p <= last_index_) {
#if defined(__arm__)
    __asm__ volatile("wfi" ::: "memory");
#endif
    p = periods_.load(std::memory_order_acquire);
  }
  info.missed = static_cast<std::uint32_t>(p - last_index_ - 1u);
  info.index = p;
  info.deadline_us = static_cast<std::uint64_t>(p) * period_us_;
  info.woke_us = now_us();
  if (info.woke_us < info.deadline_us) info.woke_us = info.deadline_us;
  last_index_ = p;
  return TickStatus::Ok;
}

}  // namespace betamu::hal::cortexm
