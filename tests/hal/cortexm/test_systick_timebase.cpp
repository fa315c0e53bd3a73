// The SysTick timebase (hal/cortexm) on injected registers: reload for the
// period, the clock from period count + counter (including a wrap whose
// interrupt is still pending), and the tick's missed-period accounting.
#include <cstdint>

#include "betamu/hal/cortexm/systick_timebase.hpp"

#include <CppUTest/TestHarness.h>

namespace cm = betamu::hal::cortexm;
using betamu::hal::TickInfo;
using betamu::hal::TickStatus;

TEST_GROUP(SysTickTimebase) {
  cm::SysTickRegisters regs{};
  volatile std::uint32_t icsr = 0;
  cm::SysTickTimebase tb{168000000u, &regs, &icsr};
  static constexpr std::uint32_t kReload = 1679999u;  // 10 ms at 168 MHz
};

TEST(SysTickTimebase, start_programs_the_reload_and_enables_the_interrupt) {
  CHECK(tb.start(10000) == TickStatus::Ok);
  UNSIGNED_LONGS_EQUAL(kReload, regs.RVR);
  UNSIGNED_LONGS_EQUAL(7u, regs.CSR);  // ENABLE | TICKINT | CLKSOURCE
  UNSIGNED_LONGS_EQUAL(1u << 25, icsr);  // stale request cleared (PENDSTCLR)
  UNSIGNED_LONGLONGS_EQUAL(10000u, tb.period_us());
}

TEST(SysTickTimebase, periods_that_do_not_fit_24_bits_are_invalid) {
  CHECK(tb.start(0) == TickStatus::Invalid);
  CHECK(tb.start(100000) == TickStatus::Invalid);  // 16.8 M counts > 2^24
  CHECK(tb.start(99000) == TickStatus::Ok);
  cm::SysTickTimebase slow{500000u, &regs, &icsr};  // below 1 MHz
  CHECK(slow.start(1000) == TickStatus::Invalid);
}

TEST(SysTickTimebase, clock_is_periods_plus_counter_progress) {
  TickInfo info;
  CHECK(tb.wait(info) == TickStatus::NotStarted);
  UNSIGNED_LONGLONGS_EQUAL(0u, tb.now_us());
  CHECK(tb.start(10000) == TickStatus::Ok);
  regs.CVR = kReload;
  UNSIGNED_LONGLONGS_EQUAL(0u, tb.now_us());
  regs.CVR = kReload - 168u * 250u;
  UNSIGNED_LONGLONGS_EQUAL(250u, tb.now_us());
  for (int i = 0; i < 3; ++i) tb.on_irq();
  regs.CVR = kReload - 168u;
  UNSIGNED_LONGLONGS_EQUAL(30001u, tb.now_us());
  UNSIGNED_LONGLONGS_EQUAL(3ull * (kReload + 1u) + 168u, tb.now_counts());
}

TEST(SysTickTimebase, a_wrap_whose_interrupt_is_pending_counts_as_a_period) {
  CHECK(tb.start(10000) == TickStatus::Ok);
  for (int i = 0; i < 3; ++i) tb.on_irq();
  // The counter has just wrapped (10 counts into the 4th period) but the
  // interrupt has not run yet (called from a higher-priority handler).
  regs.CVR = kReload - 10u;
  icsr = 1u << 26;  // PENDSTSET
  UNSIGNED_LONGLONGS_EQUAL(4ull * (kReload + 1u) + 10u, tb.now_counts());
  UNSIGNED_LONGLONGS_EQUAL(40000u, tb.now_us());
  icsr = 0;
  tb.on_irq();  // served
  UNSIGNED_LONGLONGS_EQUAL(4ull * (kReload + 1u) + 10u, tb.now_counts());
}

TEST(SysTickTimebase, wait_returns_each_new_period_and_counts_the_missed_ones) {
  CHECK(tb.start(10000) == TickStatus::Ok);
  regs.CVR = kReload;
  tb.on_irq();
  TickInfo info;
  CHECK(tb.wait(info) == TickStatus::Ok);
  UNSIGNED_LONGLONGS_EQUAL(1u, info.index);
  UNSIGNED_LONGLONGS_EQUAL(10000u, info.deadline_us);
  UNSIGNED_LONGS_EQUAL(0u, info.missed);
  CHECK(info.woke_us >= info.deadline_us);
  for (int i = 0; i < 3; ++i) tb.on_irq();  // the caller was late by two periods
  CHECK(tb.wait(info) == TickStatus::Ok);
  UNSIGNED_LONGLONGS_EQUAL(4u, info.index);
  UNSIGNED_LONGLONGS_EQUAL(40000u, info.deadline_us);
  UNSIGNED_LONGS_EQUAL(2u, info.missed);
}

// 2^32 periods are 497 days at 10 ms and 49.7 days at 1 ms: the count of
// periods must not wrap at 32 bits. Started just below 2^32 periods, stepped
// across: now_us() keeps increasing by exactly the period and wait() returns
// every period with its index and deadline.
TEST(SysTickTimebase, the_clock_and_the_tick_run_on_across_2_to_the_32_periods) {
  for (std::uint64_t period_us : {10000ull, 1000ull}) {
    CHECK(tb.start(period_us) == TickStatus::Ok);
    const std::uint32_t reload = regs.RVR;
    const std::uint64_t first = (1ull << 32) - 3u;
    tb.preset_periods(first);
    regs.CVR = reload - 168u * 7u;  // 7 us into the period
    std::uint64_t prev_us = tb.now_us();
    UNSIGNED_LONGLONGS_EQUAL(first * period_us + 7u, prev_us);
    TickInfo info;
    for (std::uint64_t k = first + 1u; k <= first + 6u; ++k) {
      tb.on_irq();
      const std::uint64_t now = tb.now_us();
      CHECK_TEXT(now > prev_us, "now_us() went backwards across 2^32 periods");
      UNSIGNED_LONGLONGS_EQUAL(k * period_us + 7u, now);
      prev_us = now;
      CHECK(tb.wait(info) == TickStatus::Ok);
      UNSIGNED_LONGLONGS_EQUAL(k, info.index);
      UNSIGNED_LONGLONGS_EQUAL(k * period_us, info.deadline_us);
      UNSIGNED_LONGS_EQUAL(0u, info.missed);
      CHECK(info.woke_us >= info.deadline_us);
    }
    // Two periods late across the wrap: counted as missed, not as 2^32.
    tb.on_irq();
    tb.on_irq();
    tb.on_irq();
    CHECK(tb.wait(info) == TickStatus::Ok);
    UNSIGNED_LONGLONGS_EQUAL(first + 9u, info.index);
    UNSIGNED_LONGS_EQUAL(2u, info.missed);
  }
}

// A wrap whose interrupt is still pending, right at the 2^32nd period.
TEST(SysTickTimebase, a_pending_wrap_at_2_to_the_32_periods_counts_as_a_period) {
  CHECK(tb.start(10000) == TickStatus::Ok);
  tb.preset_periods((1ull << 32) - 1u);
  regs.CVR = kReload - 10u;
  icsr = 1u << 26;  // PENDSTSET: the 2^32nd period began, its interrupt not served
  UNSIGNED_LONGLONGS_EQUAL((1ull << 32) * (kReload + 1u) + 10u, tb.now_counts());
  icsr = 0;
  tb.on_irq();
  UNSIGNED_LONGLONGS_EQUAL((1ull << 32) * (kReload + 1u) + 10u, tb.now_counts());
}
