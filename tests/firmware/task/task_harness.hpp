// A hand-made bus for the control task's unit tests: each input frame every
// 10 ms (2 ms after each 10 ms boundary), ticks every 10 ms on the boundaries,
// each sender switchable on and off, extra frames injectable at any time.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <vector>

#include "betamu/protocol/can_matrix.hpp"
#include "betamu/task/control_task.hpp"

namespace task_test {

using betamu::hal::CanFrame;
using betamu::hal::TimedCanFrame;
namespace protocol = betamu::protocol;

/// Frames with a receive time <= the tick's time, in time order.
class Source : public betamu::task::FrameSource {
 public:
  std::vector<TimedCanFrame> pending;
  std::uint64_t limit_us = 0;
  bool next(TimedCanFrame& out) override {
    if (pending.empty() || pending.front().time_us > limit_us) return false;
    out = pending.front();
    pending.erase(pending.begin());
    return true;
  }
  void push(const TimedCanFrame& f) {
    auto it = std::upper_bound(pending.begin(), pending.end(), f.time_us,
                               [](std::uint64_t t, const TimedCanFrame& g) { return t < g.time_us; });
    pending.insert(it, f);
  }
};

class Sink : public betamu::task::FrameSink {
 public:
  std::vector<CanFrame> sent;
  bool fail = false;
  bool off = false;
  bool send(const CanFrame& f) override {
    sent.push_back(f);
    return !fail;
  }
  std::uint32_t events = 0;  ///< bus-off transitions reported
  bool bus_off() const override { return off; }
  std::uint32_t bus_off_events() const override { return events; }
};

/// A clock that advances by step_us at every reading.
class SteppingClock : public betamu::task::ExecClock {
 public:
  mutable std::uint64_t now = 0;
  std::uint64_t step_us = 100;
  std::uint64_t now_us() const override {
    const std::uint64_t t = now;
    now += step_us;
    return t;
  }
};

/// What each sender puts on the bus.
struct Feed {
  bool imu = true, steering = true, wheels_front = true, wheels_rear = true;
  bool motors_front = true, motors_rear = true, ground = false;
  bool yaw_valid = true, lat_valid = true, long_valid = true, steer_valid = true;
  bool wheel_valid[4] = {true, true, true, true};
  float speed_mps = 20.0f;          ///< straight driving at this speed
  float wheel_radius_m = 0.28f;
  float steering_wheel_rad = 0.0f;
  float yaw_rate_radps = 0.0f;
  float lat_accel_mps2 = 0.0f;
  float motor_current_a = 20.0f;
  std::uint8_t counter[protocol::kRxMsgCount] = {};

  void emit(std::uint64_t t_us, Source& src) {
    TimedCanFrame f;
    f.time_us = t_us;
    auto put = [&](protocol::RxMsg m) {
      std::uint8_t& c = counter[static_cast<unsigned>(m)];
      c = protocol::next_counter(c);
      return c;
    };
    if (imu) {
      protocol::ImuSignals s;
      s.yaw_rate_radps = yaw_rate_radps;
      s.lat_accel_mps2 = lat_accel_mps2;
      s.long_accel_mps2 = 0.0f;
      s.yaw_rate_valid = yaw_valid;
      s.lat_accel_valid = lat_valid;
      s.long_accel_valid = long_valid;
      protocol::pack_imu(s, put(protocol::RxMsg::Imu), f.frame);
      src.push(f);
    }
    if (steering) {
      protocol::SteeringSignals s;
      s.angle_rad = steering_wheel_rad;
      s.angle_valid = steer_valid;
      protocol::pack_steering(s, put(protocol::RxMsg::Steering), f.frame);
      src.push(f);
    }
    const float w = speed_mps / wheel_radius_m;
    if (wheels_front) {
      protocol::WheelSpeedSignals s{w, w, wheel_valid[0], wheel_valid[1]};
      protocol::pack_wheel_speed(protocol::kIdWheelSpeedFront, s,
                                 put(protocol::RxMsg::WheelSpeedFront), f.frame);
      src.push(f);
    }
    if (wheels_rear) {
      protocol::WheelSpeedSignals s{w, w, wheel_valid[2], wheel_valid[3]};
      protocol::pack_wheel_speed(protocol::kIdWheelSpeedRear, s,
                                 put(protocol::RxMsg::WheelSpeedRear), f.frame);
      src.push(f);
    }
    if (motors_front) {
      protocol::MotorCurrentSignals s{motor_current_a, motor_current_a, true, true};
      protocol::pack_motor_current(protocol::kIdMotorCurrentFront, s,
                                   put(protocol::RxMsg::MotorCurrentFront), f.frame);
      src.push(f);
    }
    if (motors_rear) {
      protocol::MotorCurrentSignals s{motor_current_a, motor_current_a, true, true};
      protocol::pack_motor_current(protocol::kIdMotorCurrentRear, s,
                                   put(protocol::RxMsg::MotorCurrentRear), f.frame);
      src.push(f);
    }
    if (ground) {
      protocol::GroundSpeedSignals s{speed_mps, true};
      protocol::pack_ground_speed(s, put(protocol::RxMsg::GroundSpeed), f.frame);
      src.push(f);
    }
  }
};

inline constexpr std::uint64_t kPeriodUs = 10000;
inline constexpr std::uint64_t kFrameOffsetUs = 2000;  ///< frames 2 ms after each boundary

/// Ticks at n * 10 ms; before tick n the feed's frames of slot n-1 arrive at
/// (n-1) * 10 ms + 2 ms.
struct Harness {
  betamu::task::ControlTask task;
  Feed feed;
  Source src;
  Sink sink;
  SteppingClock clock;
  std::uint64_t n = 0;  ///< next tick index

  explicit Harness(const betamu::Params& p, betamu::core::Estimator* linear = nullptr) {
    task.init(p, linear);
  }
  std::uint64_t next_tick_us() const { return n * kPeriodUs; }
  std::uint64_t last_tick_us() const { return (n - 1) * kPeriodUs; }
  void step() {
    if (n > 0) feed.emit((n - 1) * kPeriodUs + kFrameOffsetUs, src);
    src.limit_us = n * kPeriodUs;
    task.tick(n * kPeriodUs, src, sink, &clock);
    ++n;
  }
  void run(unsigned ticks) {
    for (unsigned i = 0; i < ticks; ++i) step();
  }
  unsigned code() const { return task.last().observer_state.fault_code; }
  bool degraded() const { return task.last().beta_mu.status.flags.degraded; }
  bool beta_valid() const { return task.last().beta_mu.status.flags.beta_valid; }
};

/// Independent CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, xorout 0xFF), bitwise.
inline std::uint8_t ref_crc(const CanFrame& f) {
  std::uint8_t bytes[9];
  bytes[0] = static_cast<std::uint8_t>(f.id & 0xFFu);
  bytes[1] = static_cast<std::uint8_t>((f.id >> 8) & 0xFFu);
  for (int i = 0; i < 7; ++i) bytes[2 + i] = f.data[i];
  std::uint8_t crc = 0xFF;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) {
      crc = static_cast<std::uint8_t>((crc & 0x80u) ? ((crc << 1) ^ 0x1Du) : (crc << 1));
    }
  }
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

}  // namespace task_test
