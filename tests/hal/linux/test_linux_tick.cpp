// LinuxClock and LinuxTick: monotonic, absolute schedule (deadlines exactly on
// the grid), lateness skips deadlines without shifting the grid, signals
// interrupt the wait. No upper bound on wall-clock time is asserted: only what
// the OS guarantees (a sleep lasts at least as long as asked).
#include <signal.h>
#include <sys/time.h>
#include <time.h>

#include <cstdint>

#include "betamu/hal/linux/linux_clock.hpp"
#include "betamu/hal/linux/linux_tick.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::hal;
using namespace betamu::hal::linux_;

namespace {
void sleep_at_least_us(std::uint64_t us) {
  const std::uint64_t until = monotonic_now_us() + us;
  while (monotonic_now_us() < until) {
    timespec ts{0, 1000000};
    nanosleep(&ts, nullptr);
  }
}
volatile sig_atomic_t g_alarms = 0;
void on_alarm(int) { g_alarms = g_alarms + 1; }
}  // namespace

TEST_GROUP(LinuxClock){};

TEST(LinuxClock, MonotonicAndMatchesClockMonotonic) {
  LinuxClock clock;
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  const std::uint64_t before = static_cast<std::uint64_t>(ts.tv_sec) * 1000000u +
                               static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
  std::uint64_t last = clock.now_us();
  CHECK(last >= before);
  for (int i = 0; i < 10000; ++i) {
    const std::uint64_t t = clock.now_us();
    CHECK(t >= last);
    last = t;
  }
  sleep_at_least_us(2000);
  CHECK(clock.now_us() >= last + 2000);
}

TEST_GROUP(LinuxTick){};

TEST(LinuxTick, RefusesBadPeriodsAndWaitBeforeStart) {
  LinuxTick tick;
  TickInfo info;
  CHECK(tick.wait(info) == TickStatus::NotStarted);
  CHECK(tick.start(0) == TickStatus::Invalid);
  CHECK(tick.start(kMaxTickPeriodUs + 1) == TickStatus::Invalid);
  CHECK(tick.wait(info) == TickStatus::NotStarted);
}

TEST(LinuxTick, DeadlinesExactlyOnTheGridAndNeverEarly) {
  LinuxTick tick;
  const std::uint64_t before = monotonic_now_us();
  CHECK(tick.start(2000) == TickStatus::Ok);
  TickInfo first;
  CHECK(tick.wait(first) == TickStatus::Ok);
  CHECK(first.deadline_us >= before + 2000);
  CHECK(first.woke_us >= first.deadline_us);
  CHECK(monotonic_now_us() >= first.deadline_us);
  std::uint64_t expect_index = first.index;
  for (int i = 0; i < 20; ++i) {
    TickInfo info;
    CHECK(tick.wait(info) == TickStatus::Ok);
    expect_index += 1 + info.missed;
    UNSIGNED_LONGLONGS_EQUAL(expect_index, info.index);
    // Absolute schedule: deadline k is exactly t0 + k * period, no accumulated error.
    UNSIGNED_LONGLONGS_EQUAL(first.deadline_us + (info.index - first.index) * 2000, info.deadline_us);
    CHECK(info.woke_us >= info.deadline_us);
    CHECK(monotonic_now_us() >= info.deadline_us);
  }
}

TEST(LinuxTick, LateCallerSkipsPassedDeadlinesOnTheGrid) {
  LinuxTick tick;
  CHECK(tick.start(10000) == TickStatus::Ok);
  TickInfo one;
  CHECK(tick.wait(one) == TickStatus::Ok);
  sleep_at_least_us(35000);  // deadlines one+1 .. one+3 have passed
  TickInfo late;
  CHECK(tick.wait(late) == TickStatus::Ok);
  CHECK(late.index >= one.index + 3);
  UNSIGNED_LONGLONGS_EQUAL(late.index - one.index - 1, late.missed);
  UNSIGNED_LONGLONGS_EQUAL(one.deadline_us + (late.index - one.index) * 10000, late.deadline_us);
  TickInfo next;
  CHECK(tick.wait(next) == TickStatus::Ok);
  CHECK(next.index > late.index);
  UNSIGNED_LONGLONGS_EQUAL(one.deadline_us + (next.index - one.index) * 10000, next.deadline_us);
}

TEST(LinuxTick, SignalInterruptsTheWaitWithoutConsumingATick) {
  struct sigaction sa {};
  sa.sa_handler = on_alarm;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;  // clock_nanosleep is never restarted anyway
  struct sigaction old {};
  sigaction(SIGALRM, &sa, &old);
  LinuxTick tick;
  CHECK(tick.start(30ull * 1000000ull) == TickStatus::Ok);  // 30 s: the alarm comes first
  g_alarms = 0;
  itimerval it{};
  it.it_value.tv_usec = 20000;
  setitimer(ITIMER_REAL, &it, nullptr);
  TickInfo info;
  info.index = 77;
  const TickStatus st = tick.wait(info);
  sigaction(SIGALRM, &old, nullptr);
  CHECK(st == TickStatus::Interrupted);
  LONGS_EQUAL(1, g_alarms);
  UNSIGNED_LONGLONGS_EQUAL(77, info.index);  // untouched
}
