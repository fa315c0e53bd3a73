// Tests of betamu-linux's loop (firmware/linux) on the host's test backends:
// a manual clock and tick (hal/loopback), a sensor node on the same in-memory
// bus (drivers/loopback). The
// schedule, the frames-before-the-deadline rule (a frame that arrives during
// the wake-up latency waits for the next tick), the statistics, the stop flag.
#include <csignal>
#include <cstdint>
#include <memory>

#include "betamu/drivers/loopback_can.hpp"
#include "betamu/hal/loopback/manual_clock.hpp"
#include "betamu/hal/loopback/manual_tick.hpp"
#include "betamu/linuxfw/latency_histogram.hpp"
#include "betamu/linuxfw/linux_loop.hpp"
#include "betamu/protocol/can_matrix.hpp"

#include <CppUTest/TestHarness.h>

namespace hal = betamu::hal;
namespace lb = betamu::hal::loopback;
namespace lbc = betamu::drivers::loopback;
namespace protocol = betamu::protocol;

namespace {

/// Sends one frame of every input, counters advancing.
struct Sensors {
  lbc::LoopbackCan& node;
  std::uint8_t c = 0;
  void send_all() {
    c = protocol::next_counter(c);
    hal::CanFrame f;
    protocol::ImuSignals imu;
    imu.yaw_rate_valid = imu.lat_accel_valid = imu.long_accel_valid = true;
    protocol::pack_imu(imu, c, f);
    node.send(f);
    protocol::pack_steering(protocol::SteeringSignals{0.0f, 0.0f, true}, c, f);
    node.send(f);
    protocol::WheelSpeedSignals ws{50.0f, 50.0f, true, true};
    protocol::pack_wheel_speed(protocol::kIdWheelSpeedFront, ws, c, f);
    node.send(f);
    protocol::pack_wheel_speed(protocol::kIdWheelSpeedRear, ws, c, f);
    node.send(f);
    protocol::MotorCurrentSignals mc{5.0f, 5.0f, true, true};
    protocol::pack_motor_current(protocol::kIdMotorCurrentFront, mc, c, f);
    node.send(f);
    protocol::pack_motor_current(protocol::kIdMotorCurrentRear, mc, c, f);
    node.send(f);
  }
};

/// A ManualTick that lets the sensors send 8 ms before each deadline, and
/// optionally wakes `late_us` after the deadline with one more IMU frame sent
/// in between (it must wait for the next tick).
class SensorTick final : public hal::PeriodicTick {
 public:
  SensorTick(lb::ManualClock& clock, Sensors& s) : clock_(clock), inner_(clock), s_(s) {}
  std::uint64_t late_us = 0;
  std::uint64_t late_from_index = ~0ull;
  std::uint64_t waits = 0;
  hal::TickStatus start(std::uint64_t p) override {
    period_ = p;
    t0_ = clock_.now_us();
    return inner_.start(p);
  }
  std::uint64_t period_us() const override { return inner_.period_us(); }
  hal::TickStatus wait(hal::TickInfo& info) override {
    ++waits;
    // Deadline k = t0 + k * period; the sensors send 8 ms before it (unless
    // the loop is already later than that).
    clock_.set_us(t0_ + waits * period_ - 8000);
    s_.send_all();
    const hal::TickStatus st = inner_.wait(info);
    if (st == hal::TickStatus::Ok && info.index >= late_from_index) {
      clock_.advance_us(late_us);
      info.woke_us = clock_.now_us();
    }
    return st;
  }

 private:
  lb::ManualClock& clock_;
  lb::ManualTick inner_;
  Sensors& s_;
  std::uint64_t period_ = 0;
  std::uint64_t t0_ = 0;
};

struct Rig {
  lb::ManualClock clock{1000000};
  lbc::LoopbackBus bus{clock};
  lbc::LoopbackCan ecu{bus};
  lbc::LoopbackCan sensor_node{bus};
  Sensors sensors{sensor_node};
  SensorTick tick{clock, sensors};
  std::unique_ptr<betamu::linuxfw::LinuxLoop> loop = std::make_unique<betamu::linuxfw::LinuxLoop>();
  Rig() {
    ecu.open();
    sensor_node.open();
    loop->init(betamu::default_params());
  }
};

}  // namespace

TEST_GROUP(linux_loop){};

TEST(linux_loop, runs_for_the_duration_on_the_absolute_schedule) {
  Rig r;
  LONGS_EQUAL(0, r.loop->run(r.ecu, r.tick, r.clock, nullptr, 1000000));
  // Deadlines at start + k * 10 ms, k = 1..100: the 100th is at the duration.
  UNSIGNED_LONGS_EQUAL(100, r.loop->stats().cycles);
  UNSIGNED_LONGS_EQUAL(100, r.loop->task().stats().cycles);
  UNSIGNED_LONGS_EQUAL(2000000, r.clock.now_us());
  UNSIGNED_LONGS_EQUAL(0, r.loop->stats().latency.max_us());
  UNSIGNED_LONGS_EQUAL(0, r.loop->stats().missed_deadlines);
  // All three frames every tick, and BETAMU_INFO at the first (once a second).
  UNSIGNED_LONGS_EQUAL(301, r.ecu.stats().tx_frames);
  UNSIGNED_LONGS_EQUAL(100, r.loop->task().stats().accepted[0]);
  UNSIGNED_LONGS_EQUAL(0, r.loop->task().last().observer_state.fault_code);
  // The inputs came 8 ms before each deadline.
  UNSIGNED_LONGS_EQUAL(8000, r.loop->task().yaw_rate().age_us);
}

TEST(linux_loop, frames_after_the_deadline_wait_for_the_next_tick) {
  Rig r;
  r.tick.late_us = 1500;  // every wake-up 1.5 ms late, the frames of the next slot sent meanwhile
  r.tick.late_from_index = 1;
  // Send a second burst during the latency by making the sensors fire again
  // after the deadline: emulate with a loop that sends once more per tick.
  struct LateTick final : public hal::PeriodicTick {
    SensorTick& t;
    Sensors& s;
    LateTick(SensorTick& tt, Sensors& ss) : t(tt), s(ss) {}
    hal::TickStatus start(std::uint64_t p) override { return t.start(p); }
    std::uint64_t period_us() const override { return t.period_us(); }
    hal::TickStatus wait(hal::TickInfo& info) override {
      const hal::TickStatus st = t.wait(info);
      protocol::ImuSignals imu;
      imu.yaw_rate_radps = 1.0f;  // a distinctive value, stamped after the deadline
      imu.yaw_rate_valid = imu.lat_accel_valid = imu.long_accel_valid = true;
      hal::CanFrame f;
      s.c = protocol::next_counter(s.c);
      protocol::pack_imu(imu, s.c, f);
      s.node.send(f);
      return st;
    }
  } late(r.tick, r.sensors);
  LONGS_EQUAL(0, r.loop->run(r.ecu, late, r.clock, nullptr, 200000));
  UNSIGNED_LONGS_EQUAL(20, r.loop->stats().cycles);
  UNSIGNED_LONGS_EQUAL(1500, r.loop->stats().latency.quantile_us(500));
  UNSIGNED_LONGS_EQUAL(1500, r.loop->stats().latency.max_us());
  // The last tick's newest sample is the frame sent 8 ms before its deadline
  // (yaw 0), not the one sent 1.5 ms after it (yaw 1.0), and that IMU frame
  // was 8 ms old. (The estimator's input is the value interpolated at the
  // deadline - 10 ms, between the late frame and this one: control_task.hpp.)
  DOUBLES_EQUAL(0.0, r.loop->task().yaw_rate().value, 1e-9);
  UNSIGNED_LONGS_EQUAL(8000, r.loop->task().yaw_rate().age_us);
}

TEST(linux_loop, stop_flag_ends_the_loop_before_the_first_tick) {
  Rig r;
  volatile std::sig_atomic_t stop = 1;
  LONGS_EQUAL(0, r.loop->run(r.ecu, r.tick, r.clock, &stop, 0));
  UNSIGNED_LONGS_EQUAL(0, r.loop->stats().cycles);
}

TEST(linux_loop, late_loop_counts_missed_deadlines_as_overruns) {
  Rig r;
  r.tick.late_us = 25000;  // wakes 25 ms late once: deadlines 6 and 7 pass, 7 runs late, 6 is missed
  r.tick.late_from_index = 5;
  struct Once final : public hal::PeriodicTick {
    SensorTick& t;
    bool done = false;
    explicit Once(SensorTick& tt) : t(tt) {}
    hal::TickStatus start(std::uint64_t p) override { return t.start(p); }
    std::uint64_t period_us() const override { return t.period_us(); }
    hal::TickStatus wait(hal::TickInfo& info) override {
      const hal::TickStatus st = t.wait(info);
      if (info.index >= 5) t.late_from_index = ~0ull;  // only once
      return st;
    }
  } once(r.tick);
  LONGS_EQUAL(0, r.loop->run(r.ecu, once, r.clock, nullptr, 200000));
  UNSIGNED_LONGS_EQUAL(1, r.loop->stats().missed_deadlines);
  UNSIGNED_LONGS_EQUAL(1, r.loop->task().stats().overruns);
  UNSIGNED_LONGS_EQUAL(19, r.loop->stats().cycles);
  // The period deviation saw the 25 ms late wake-up.
  UNSIGNED_LONGS_EQUAL(25000, r.loop->stats().period_dev_max_us);
}

TEST(linux_loop, latency_histogram_quantiles) {
  auto h = std::make_unique<betamu::linuxfw::LatencyHistogram>();
  UNSIGNED_LONGS_EQUAL(0, h->quantile_us(500));
  for (std::uint64_t v = 1; v <= 100; ++v) h->add(v);
  UNSIGNED_LONGS_EQUAL(50, h->quantile_us(500));
  UNSIGNED_LONGS_EQUAL(99, h->quantile_us(990));
  UNSIGNED_LONGS_EQUAL(100, h->quantile_us(1000));
  h->add(1000000);  // beyond the last bin
  UNSIGNED_LONGS_EQUAL(1000000, h->max_us());
  UNSIGNED_LONGS_EQUAL(1000000, h->quantile_us(1000));
}
