// Tests of the tick body every fixed-rate loop shares (betamu::task::run_tick,
// firmware/task/tick_loop.hpp) on the host backends: the manual clock and tick
// (hal/loopback) and the in-memory CAN bus (drivers/loopback), a sensor node
// on the same bus. Missed deadlines are reported at the tick's time (FaultCode
// 7 on the same tick), frames received after the tick's time wait for the
// next tick, and a replay's tick time other than the deadline is honoured.
#include <cstdint>
#include <memory>

#include "betamu/drivers/loopback_can.hpp"
#include "betamu/hal/loopback/manual_clock.hpp"
#include "betamu/hal/loopback/manual_tick.hpp"
#include "betamu/params.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/task/bus_adapters.hpp"
#include "betamu/task/control_task.hpp"
#include "betamu/task/tick_loop.hpp"

#include <CppUTest/TestHarness.h>

namespace hal = betamu::hal;
namespace lb = betamu::hal::loopback;
namespace lbc = betamu::drivers::loopback;
namespace protocol = betamu::protocol;
namespace task = betamu::task;

namespace {

constexpr std::uint64_t kPeriodUs = 10000;  ///< the default vehicle's 10 ms period

/// One loop as every backend runs it: ManualTick on a ManualClock, the task
/// fed from and publishing to a loopback bus, a sensor node beside it.
struct Rig {
  lb::ManualClock clock{1000000};
  lb::ManualTick tick{clock};
  lbc::LoopbackBus bus{clock};
  lbc::LoopbackCan ecu{bus};
  lbc::LoopbackCan sensors{bus};
  task::BusSource rx{ecu};
  task::BusSink tx{ecu};
  task::HalExecClock exec{clock};
  std::unique_ptr<task::ControlTask> t = std::make_unique<task::ControlTask>();
  std::uint8_t counter = 0;
  hal::TickInfo info;

  Rig() {
    ecu.open();
    sensors.open();
    t->init(betamu::default_params());
    CHECK(tick.start(kPeriodUs) == hal::TickStatus::Ok);
  }
  /// One IMU frame from the sensor node, now.
  void send_imu() {
    counter = protocol::next_counter(counter);
    protocol::ImuSignals imu;
    imu.yaw_rate_valid = imu.lat_accel_valid = imu.long_accel_valid = true;
    hal::CanFrame f;
    protocol::pack_imu(imu, counter, f);
    CHECK(sensors.send(f) == hal::CanStatus::Ok);
  }
  /// Waits for the next deadline and runs the shared body at it.
  void run_at_deadline() {
    CHECK(tick.wait(info) == hal::TickStatus::Ok);
    task::run_tick(*t, info, rx, tx, &exec);
  }
  std::uint32_t imu_accepted() const {
    return t->stats().accepted[static_cast<std::uint32_t>(protocol::RxMsg::Imu)];
  }
  /// The condition of FaultCode 7 (an overrun in the last 100 ms) on the last
  /// tick: the published code is the smallest active one, and without sensor
  /// frames the missing inputs' codes come first.
  bool overrun() const { return t->last().conditions.overrun; }
};

}  // namespace

TEST_GROUP(tick_loop){};

TEST(tick_loop, runs_the_task_at_each_deadline) {
  Rig r;
  for (int k = 1; k <= 5; ++k) {
    r.run_at_deadline();
    UNSIGNED_LONGS_EQUAL(1000000u + static_cast<std::uint64_t>(k) * kPeriodUs,
                         r.t->last().tick_time_us);
  }
  UNSIGNED_LONGS_EQUAL(5, r.t->stats().cycles);
  UNSIGNED_LONGS_EQUAL(0, r.t->stats().overruns);
  // Three frames a tick, BETAMU_INFO at the first.
  UNSIGNED_LONGS_EQUAL(16, r.ecu.stats().tx_frames);
}

TEST(tick_loop, frames_after_the_tick_time_wait_for_the_next_tick) {
  Rig r;
  r.clock.set_us(1000000u + kPeriodUs - 2000u);
  r.send_imu();  // 2 ms before deadline 1
  CHECK(r.tick.wait(r.info) == hal::TickStatus::Ok);
  r.clock.advance_us(700u);  // a late wake-up ...
  r.send_imu();              // ... during which one more frame arrives
  r.info.woke_us = r.clock.now_us();
  task::run_tick(*r.t, r.info, r.rx, r.tx, &r.exec);
  UNSIGNED_LONGS_EQUAL(1, r.imu_accepted());
  UNSIGNED_LONGS_EQUAL(2000, r.t->yaw_rate().age_us);
  r.run_at_deadline();  // the held frame belongs to tick 2
  UNSIGNED_LONGS_EQUAL(2, r.imu_accepted());
  UNSIGNED_LONGS_EQUAL(kPeriodUs - 700u, r.t->yaw_rate().age_us);
}

TEST(tick_loop, missed_deadlines_are_an_overrun_on_the_same_tick) {
  Rig r;
  r.run_at_deadline();
  UNSIGNED_LONGS_EQUAL(0, r.t->stats().overruns);
  CHECK_FALSE(r.overrun());
  // The loop comes back 3.4 periods late: deadlines 2, 3 and 4 have passed,
  // 2 and 3 are skipped, 4 runs 4 ms after its time.
  r.clock.advance_us(3u * kPeriodUs + 4000u);
  CHECK(r.tick.wait(r.info) == hal::TickStatus::Ok);
  UNSIGNED_LONGS_EQUAL(2, r.info.missed);
  UNSIGNED_LONGS_EQUAL(4, r.info.index);
  CHECK(r.info.woke_us > r.info.deadline_us);
  task::run_tick(*r.t, r.info, r.rx, r.tx, &r.exec);
  UNSIGNED_LONGS_EQUAL(2, r.t->stats().overruns);
  CHECK_TRUE(r.overrun());  // on this tick, not one later
  // Held for 100 ms of tick time (docs/control-task.md), then gone.
  for (int k = 0; k < 9; ++k) r.run_at_deadline();
  CHECK_TRUE(r.overrun());
  r.run_at_deadline();
  CHECK_FALSE(r.overrun());
}

TEST(tick_loop, the_wake_up_time_would_hide_the_code_for_a_tick) {
  // Why run_tick reports at the tick's time: the task's time base is the
  // tick time, and an overrun stamped at the later wake-up time lies in the
  // tick's future, so the code would show only from the next tick.
  Rig r;
  r.run_at_deadline();
  r.clock.advance_us(2u * kPeriodUs + 4000u);
  CHECK(r.tick.wait(r.info) == hal::TickStatus::Ok);
  UNSIGNED_LONGS_EQUAL(1, r.info.missed);
  r.t->note_missed_deadlines(r.info.missed, r.info.woke_us);
  r.rx.set_limit(r.info.deadline_us);
  r.t->tick(r.info.deadline_us, r.rx, r.tx, &r.exec);
  CHECK_FALSE(r.overrun());
  r.run_at_deadline();
  CHECK_TRUE(r.overrun());
}

TEST(tick_loop, a_replay_runs_at_its_own_tick_time) {
  // The on-target replay paces the ticks with the real tick but runs them on
  // the log's clock: the task sees the log's time, the frames up to it.
  Rig r;
  constexpr std::uint64_t kLogT0 = 50000000u;  // 50 s on the log's clock
  CHECK(r.tick.wait(r.info) == hal::TickStatus::Ok);
  task::run_tick(*r.t, r.info, kLogT0, r.rx, r.tx, &r.exec);
  UNSIGNED_LONGS_EQUAL(kLogT0, r.t->last().tick_time_us);
  UNSIGNED_LONGS_EQUAL(kLogT0, r.rx.limit_us);
  CHECK(r.tick.wait(r.info) == hal::TickStatus::Ok);
  r.info.missed = 1;  // as if one period had been skipped
  task::run_tick(*r.t, r.info, kLogT0 + kPeriodUs, r.rx, r.tx, &r.exec);
  UNSIGNED_LONGS_EQUAL(1, r.t->stats().overruns);
  CHECK_TRUE(r.overrun());
}
