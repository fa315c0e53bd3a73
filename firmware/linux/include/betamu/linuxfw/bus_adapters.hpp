// Adapters between the HAL (CanBus, Clock) and the control task's small
// frame interfaces, as betamu-linux (and the ECU) use them. No heap.
#pragma once

#include <cstdint>

#include "betamu/hal/can.hpp"
#include "betamu/task/control_task.hpp"

namespace betamu::linuxfw {

/// Frames of a HAL CanBus that were received no later than limit_us. A frame
/// received after the tick's deadline (during the wake-up latency) is held
/// back for the next tick, so that tick k sees exactly the frames received
/// before its deadline, as in replay.
class BusSource final : public task::FrameSource {
 public:
  explicit BusSource(hal::CanBus& bus) : bus_(bus) {}
  std::uint64_t limit_us = 0;  ///< the current tick's deadline, us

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
class BusSink final : public task::FrameSink {
 public:
  explicit BusSink(hal::CanBus& bus) : bus_(bus) {}
  bool send(const hal::CanFrame& f) override { return bus_.send(f) == hal::CanStatus::Ok; }
  bool bus_off() const override { return bus_.state() == hal::CanBusState::BusOff; }

 private:
  hal::CanBus& bus_;
};

/// Wake-up latency histogram (1 us bins up to kBins - 1 us, one overflow bin)
/// for median / p99 / max without allocation.
class LatencyHistogram {
 public:
  static constexpr std::uint32_t kBins = 20001;  ///< 0..20000 us; the last bin is ">= 20 ms"
  void add(std::uint64_t latency_us) {
    const std::uint64_t b = latency_us < kBins - 1 ? latency_us : kBins - 1;
    ++bins_[b];
    ++count_;
    if (latency_us > max_us_) max_us_ = latency_us;
  }
  std::uint64_t count() const { return count_; }
  std::uint64_t max_us() const { return max_us_; }
  /// Smallest latency L (us) with at least permille/1000 of the samples <= L
  /// (500: median, 990: p99); 0 when empty.
  std::uint64_t quantile_us(std::uint32_t permille) const {
    if (count_ == 0) return 0;
    std::uint64_t need = (static_cast<std::uint64_t>(permille) * count_ + 999u) / 1000u;
    if (need < 1) need = 1;
    std::uint64_t seen = 0;
    for (std::uint32_t b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (seen >= need) return b == kBins - 1 ? max_us_ : b;
    }
    return max_us_;
  }

 private:
  std::uint32_t bins_[kBins] = {};
  std::uint64_t count_ = 0;
  std::uint64_t max_us_ = 0;
};

}  // namespace betamu::linuxfw
