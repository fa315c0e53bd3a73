// Adapters between the HAL (CanBus, Clock) and the control task's frame and
// clock interfaces: the same classes serve betamu-linux (SocketCAN) and the
// production ECU image (bxCAN, SysTick timebase). No heap.
#pragma once

#include <cstdint>

#include "betamu/hal/can.hpp"
#include "betamu/hal/clock.hpp"
#include "betamu/task/control_task.hpp"
#include "betamu/task/tick_loop.hpp"

namespace betamu::task {

/// Frames of a HAL CanBus that were received no later than limit_us. A frame
/// received after the tick's deadline (during the wake-up latency) is held
/// back for the next tick, so that tick k sees exactly the frames received
/// before its deadline, as in replay.
class BusSource final : public TickFrameSource {
 public:
  explicit BusSource(hal::CanBus& bus) : bus_(bus) {}
  std::uint64_t limit_us = 0;  ///< the current tick's deadline, us (run_tick sets it)

  void set_limit(std::uint64_t t_us) override { limit_us = t_us; }

  bool next(hal::TimedCanFrame& out) override {
    if (!held_) {
      const hal::CanStatus st = bus_.receive(pending_);
      if (st != hal::CanStatus::Ok) {
        last_status_ = st;
        return false;
      }
      held_ = true;
    }
    if (pending_.time_us > limit_us) return false;
    out = pending_;
    held_ = false;
    return true;
  }
  hal::CanStatus last_status() const { return last_status_; }

 private:
  hal::CanBus& bus_;
  hal::TimedCanFrame pending_{};
  bool held_ = false;
  hal::CanStatus last_status_ = hal::CanStatus::Ok;
};

/// Sends through a HAL CanBus; TxFull, BusOff, Down and IoError are transmit
/// failures (FaultCode 9).
class BusSink final : public FrameSink {
 public:
  explicit BusSink(hal::CanBus& bus) : bus_(bus) {}
  bool send(const hal::CanFrame& f) override { return bus_.send(f) == hal::CanStatus::Ok; }
  bool bus_off() const override { return bus_.state() == hal::CanBusState::BusOff; }
  std::uint32_t bus_off_events() const override { return bus_.stats().bus_off_events; }

 private:
  hal::CanBus& bus_;
};

/// The task's execution clock is the HAL clock.
class HalExecClock final : public ExecClock {
 public:
  explicit HalExecClock(const hal::Clock& c) : c_(c) {}
  std::uint64_t now_us() const override { return c_.now_us(); }

 private:
  const hal::Clock& c_;
};

}  // namespace betamu::task
