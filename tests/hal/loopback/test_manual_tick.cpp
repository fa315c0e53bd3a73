// The tick's absolute schedule (no drift, missed ticks skipped on the grid),
// checked on the manual clock.
#include <cstdint>

#include "betamu/hal/loopback/manual_clock.hpp"
#include "betamu/hal/loopback/manual_tick.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::hal;
using namespace betamu::hal::loopback;

TEST_GROUP(ManualTick) {
  ManualClock clock{1000000};
  ManualTick tick{clock};
};

TEST(ManualTick, NotStartedAndInvalidPeriod) {
  TickInfo info;
  CHECK(tick.wait(info) == TickStatus::NotStarted);
  CHECK(tick.start(0) == TickStatus::Invalid);
  CHECK(tick.start(kMaxTickPeriodUs + 1) == TickStatus::Invalid);
  CHECK(tick.wait(info) == TickStatus::NotStarted);
}

TEST(ManualTick, DeadlinesOnTheGridWhateverTheWorkTime) {
  CHECK(tick.start(10000) == TickStatus::Ok);
  UNSIGNED_LONGLONGS_EQUAL(10000, tick.period_us());
  TickInfo info;
  for (std::uint64_t k = 1; k <= 100; ++k) {
    CHECK(tick.wait(info) == TickStatus::Ok);
    UNSIGNED_LONGLONGS_EQUAL(k, info.index);
    UNSIGNED_LONGLONGS_EQUAL(1000000 + k * 10000, info.deadline_us);
    UNSIGNED_LONGLONGS_EQUAL(info.deadline_us, info.woke_us);
    UNSIGNED_LONGS_EQUAL(0, info.missed);
    clock.advance_us(1234 + (k % 7) * 1000);  // work shorter than a period, varying
  }
}

TEST(ManualTick, LateCallerRunsAtOnceThenSkipsMissedDeadlines) {
  CHECK(tick.start(10000) == TickStatus::Ok);
  TickInfo info;
  CHECK(tick.wait(info) == TickStatus::Ok);  // k = 1 at 1.010 s
  clock.advance_us(15000);                   // overrun into period 2: 1.025 s
  CHECK(tick.wait(info) == TickStatus::Ok);
  UNSIGNED_LONGLONGS_EQUAL(2, info.index);   // late, not skipped
  UNSIGNED_LONGLONGS_EQUAL(1020000, info.deadline_us);
  UNSIGNED_LONGLONGS_EQUAL(1025000, info.woke_us);
  UNSIGNED_LONGS_EQUAL(0, info.missed);
  clock.advance_us(31000);                   // 1.056 s: deadlines 3, 4, 5 passed
  CHECK(tick.wait(info) == TickStatus::Ok);
  UNSIGNED_LONGLONGS_EQUAL(5, info.index);
  UNSIGNED_LONGS_EQUAL(2, info.missed);
  UNSIGNED_LONGLONGS_EQUAL(1050000, info.deadline_us);
  CHECK(tick.wait(info) == TickStatus::Ok);  // back on the grid
  UNSIGNED_LONGLONGS_EQUAL(6, info.index);
  UNSIGNED_LONGLONGS_EQUAL(1060000, info.deadline_us);
  UNSIGNED_LONGLONGS_EQUAL(1060000, clock.now_us());
}

TEST(ManualTick, ScheduleArithmetic) {
  TickSchedule s{100, 10, 0};
  std::uint32_t missed = 99;
  UNSIGNED_LONGLONGS_EQUAL(1, s.next_index(100, missed));
  UNSIGNED_LONGS_EQUAL(0, missed);
  UNSIGNED_LONGLONGS_EQUAL(1, s.next_index(119, missed));
  UNSIGNED_LONGLONGS_EQUAL(2, s.next_index(120, missed));
  UNSIGNED_LONGS_EQUAL(1, missed);
  UNSIGNED_LONGLONGS_EQUAL(1000, s.next_index(100 + 10000 + 5, missed));
  UNSIGNED_LONGS_EQUAL(999, missed);
}

TEST_GROUP(ManualClock){};

TEST(ManualClock, NeverGoesBack) {
  ManualClock c(50);
  UNSIGNED_LONGLONGS_EQUAL(50, c.set_us(10));
  UNSIGNED_LONGLONGS_EQUAL(70, c.advance_us(20));
  UNSIGNED_LONGLONGS_EQUAL(UINT64_MAX, c.advance_us(UINT64_MAX));
}
