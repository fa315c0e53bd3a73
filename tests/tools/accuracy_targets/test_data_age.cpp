// Data age (docs/performance.md, "Data age"; docs/control-task.md, "Input
// alignment"): the control task measures the expected senders' phases behind
// the tick during its start-up window and chooses the smallest alignment
// delay D that covers the oldest one plus its jitter plus kAlignMarginUs, at
// most one sender period. Replayed in-process on simulator logs whose sender
// phases are set and whose ticks lie on the simulator's clock, so the phases
// behind the tick are known: D and the data age (BETA_MU send time minus the
// instant the inputs describe; the replay's execution time is 0) are asserted
// against the formula and the targets.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "betamu/task/control_task.hpp"
#include "scenario_run.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using betamu::accuracy::ScenarioRun;
namespace task = betamu::task;

constexpr double kJitterS = 0.0003;  ///< the simulator's default send jitter, +- s

struct AgeRun {
  ScenarioRun run;
  std::uint64_t delay_us = 0;       ///< the chosen D
  std::uint64_t in_use_us = 0;      ///< the D in use (the chosen one when kAlignUseMeasuredDelay)
  std::uint64_t age_p50_us = 0;     ///< data age median over the ticks after D was chosen
  std::uint64_t age_max_us = 0;
  std::uint64_t held_ticks = 0;
  bool chosen = false;
};

/// fig4_lane_change with each sender's phase after the tick grid (ms, in
/// RxMsg order: IMU, STEERING, WHEEL_SPEED_FRONT, WHEEL_SPEED_REAR,
/// MOTOR_CURRENT_FRONT, MOTOR_CURRENT_REAR, GROUND_SPEED).
AgeRun run_with_phases(const std::vector<double>& phases_ms) {
  AgeRun a;
  betamu::Params p;
  std::string err;
  if (!betamu::accuracy::default_vehicle(p, err)) FAIL(err.c_str());
  betamu::sim::Scenario sc;
  if (!betamu::sim::load_scenario("fig4_lane_change", sc, err)) FAIL(err.c_str());
  sc.sensors.jitter_s = kJitterS;
  for (std::size_t f = 0; f < phases_ms.size() && f < betamu::sim::kFrameCount; ++f) {
    sc.sensors.phase_s[f] = phases_ms[f] * 1e-3;
  }
  if (!betamu::accuracy::run_scenario_on_the_clock(sc, "fig4_lane_change", p, a.run, err)) {
    FAIL(err.c_str());
  }
  const task::TaskStatistics& st = a.run.replay.stats;
  a.chosen = st.align_chosen;
  a.delay_us = st.align_delay_chosen_us;
  a.in_use_us = st.align_delay_us;
  a.held_ticks = st.align_held_ticks;
  std::vector<std::uint64_t> ages;
  for (const auto& t : a.run.replay.ticks) {
    if (t.time_us < st.align_chosen_at_us || !t.report.data_age_valid) continue;
    ages.push_back(t.report.data_age_us);
    a.age_max_us = std::max(a.age_max_us, t.report.data_age_us);
  }
  if (ages.empty()) FAIL("no tick after the alignment delay was chosen");
  std::sort(ages.begin(), ages.end());
  a.age_p50_us = ages[(ages.size() - 1) / 2];
  std::printf("\n  phases behind the tick: D chosen %llu us (in use %llu us), data age p50 %llu us, max %llu us, held ticks %llu, beta RMS %.4f deg",
              static_cast<unsigned long long>(a.delay_us), static_cast<unsigned long long>(a.in_use_us),
              static_cast<unsigned long long>(a.age_p50_us),
              static_cast<unsigned long long>(a.age_max_us),
              static_cast<unsigned long long>(a.held_ticks), a.run.nonlinear.beta_all.rms_deg);
  return a;
}

/// The oldest expected sender's nominal age at the tick that takes it, us: a
/// phase P after the grid arrives 10 ms - P before the next tick (the default
/// vehicle expects every input but GROUND_SPEED).
std::uint64_t oldest_age_us(const std::vector<double>& phases_ms) {
  double lo = 10.0;
  for (std::size_t f = 0; f + 1 < phases_ms.size(); ++f) lo = std::min(lo, phases_ms[f]);
  return static_cast<std::uint64_t>((10.0 - lo) * 1000.0 + 0.5);
}
std::uint64_t spread_us(const std::vector<double>& phases_ms) {
  double lo = 10.0, hi = 0.0;
  for (std::size_t f = 0; f + 1 < phases_ms.size(); ++f) {
    lo = std::min(lo, phases_ms[f]);
    hi = std::max(hi, phases_ms[f]);
  }
  return static_cast<std::uint64_t>((hi - lo) * 1000.0 + 0.5);
}

/// D = the oldest age + the jitter the window saw (0..kJitterS) + the margin.
void check_delay(const AgeRun& a, const std::vector<double>& phases_ms) {
  CHECK_TRUE(a.chosen);
  const std::uint64_t oldest = oldest_age_us(phases_ms);
  const auto jitter_us = static_cast<std::uint64_t>(kJitterS * 1e6);
  CHECK(a.delay_us >= oldest + task::kAlignMarginUs);
  CHECK(a.delay_us <= oldest + jitter_us + task::kAlignMarginUs);
  UNSIGNED_LONGS_EQUAL(task::kAlignUseMeasuredDelay ? a.delay_us : task::kAlignDelayMaxUs,
                       a.in_use_us);
  // Every input interpolated at tick - D: the data age is D on every tick.
  UNSIGNED_LONGS_EQUAL(a.in_use_us, a.age_p50_us);
  UNSIGNED_LONGS_EQUAL(a.in_use_us, a.age_max_us);
  UNSIGNED_LONGS_EQUAL(0, a.held_ticks);
}

}  // namespace

TEST_GROUP(data_age){};

// All senders within +-1 ms of one phase, the tick 0.5..2.5 ms after them:
// data age <= 5 ms and <= the phase spread + 2 ms (one period before: 10 ms).
TEST(data_age, senders_sharing_a_phase_give_at_most_5_ms) {
  const std::vector<double> ph = {8.5, 7.5, 9.5, 9.0, 8.0, 8.8, 9.2};
  const AgeRun a = run_with_phases(ph);
  check_delay(a, ph);
  CHECK(a.delay_us <= 5000u);
  CHECK(a.delay_us <= spread_us(ph) + 2000u);
  if (task::kAlignUseMeasuredDelay) {
    CHECK(a.age_p50_us <= 5000u);
    CHECK(a.age_p50_us <= spread_us(ph) + 2000u);
  }
}

// Senders spread over 6.5 ms, the tick 0.5 ms after the latest: data age
// <= the spread + 2 ms.
TEST(data_age, spread_senders_give_at_most_the_spread_plus_2_ms) {
  const std::vector<double> ph = {9.5, 3.0, 5.0, 6.0, 4.0, 7.5, 1.0};
  const AgeRun a = run_with_phases(ph);
  check_delay(a, ph);
  CHECK(a.delay_us <= spread_us(ph) + 2000u);
  if (task::kAlignUseMeasuredDelay) CHECK(a.age_p50_us <= spread_us(ph) + 2000u);
}

// The tick's own phase is the platform's: a cluster that lies 3..5 ms before
// the tick gives D = its oldest age + jitter + margin, beyond 5 ms (the
// target needs the tick after the senders).
TEST(data_age, the_delay_follows_the_oldest_sender_behind_the_tick) {
  const std::vector<double> ph = {6.0, 5.0, 7.0, 6.5, 5.5, 6.8, 6.2};
  const AgeRun a = run_with_phases(ph);
  check_delay(a, ph);
  CHECK(a.delay_us > 5000u);
}

// A sender on the tick (its frames jitter to either side of it, newest
// samples aged about 0 or about 10 ms) makes D one period, the most: no
// shorter D would interpolate its late frames. Some ticks hold it (by at most
// its jitter beyond 10 ms).
TEST(data_age, a_sender_on_the_tick_makes_the_delay_one_period) {
  const std::vector<double> ph = {10.0, 7.5, 9.5, 9.0, 8.0, 8.8, 9.2};
  const AgeRun a = run_with_phases(ph);
  CHECK_TRUE(a.chosen);
  UNSIGNED_LONGS_EQUAL(task::kAlignDelayMaxUs, a.delay_us);
  UNSIGNED_LONGS_EQUAL(task::kAlignDelayMaxUs, a.in_use_us);
  UNSIGNED_LONGS_EQUAL(task::kAlignDelayMaxUs, a.age_p50_us);
  CHECK(a.age_max_us <= task::kAlignDelayMaxUs + static_cast<std::uint64_t>(kJitterS * 1e6));
  CHECK(a.held_ticks > 0u);
}
