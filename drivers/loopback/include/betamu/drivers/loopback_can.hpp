// Loopback CAN driver: an in-memory CAN bus shared by several nodes of one
// process, for unit tests and the host's loop tests (no OS, no threads,
// deterministic). A controller like drivers/bxcan and drivers/socketcan, so it
// lives with them; its clock is any hal::Clock (hal/loopback's ManualClock in
// the tests).
//
//   ManualClock clock;
//   LoopbackBus bus(clock);
//   LoopbackCan ecu(bus), sensor(bus);
//   ecu.open(); sensor.open();
//   sensor.send(frame);          // ecu.receive() now returns it, sensor's does not
//
// Semantics, as on a real bus with SocketCAN's defaults:
// - send() delivers the frame at once to every OTHER open node whose filters
//   accept it (own-message rule: a node never receives its own frames),
//   stamped with the bus clock's now_us().
// - Each node has a receive queue of kLoopbackRxCapacity frames; a frame
//   arriving at a full queue is lost and counted in that node's rx_overruns.
// - Filters are applied in software: rejected frames count rx_dropped_filter.
// - An FD frame reaching a node built without FD counts rx_errors there.
// - A node that is BusOff sends nothing (BusOff) and receives nothing.
// - Fault injection: LoopbackBus::set_tx_full, LoopbackCan::inject_*,
//   set_link_down.
#pragma once

#include <cstddef>
#include <cstdint>

#include "betamu/hal/can.hpp"
#include "betamu/hal/clock.hpp"

namespace betamu::drivers::loopback {

using hal::CanBus;
using hal::CanBusState;
using hal::CanErrorCounters;
using hal::CanFilter;
using hal::CanFrame;
using hal::CanStats;
using hal::CanStatus;
using hal::Clock;
using hal::kCanMaxFilters;
using hal::TimedCanFrame;

inline constexpr std::size_t kLoopbackMaxNodes = 8;
inline constexpr std::size_t kLoopbackRxCapacity = 64;

class LoopbackCan;

class LoopbackBus {
 public:
  explicit LoopbackBus(const Clock& clock) : clock_(clock) {}
  LoopbackBus(const LoopbackBus&) = delete;
  LoopbackBus& operator=(const LoopbackBus&) = delete;

  /// While set, every send() on this bus returns TxFull (a full transmit
  /// queue), and the frame goes nowhere.
  void set_tx_full(bool full) { tx_full_ = full; }
  bool tx_full() const { return tx_full_; }

  /// Nodes currently open on the bus.
  std::size_t node_count() const;
  /// Frames carried by the bus (sent with Ok) since construction.
  std::uint32_t frames_carried() const { return carried_; }
  const Clock& clock() const { return clock_; }

 private:
  friend class LoopbackCan;
  bool attach(LoopbackCan* node);
  void detach(const LoopbackCan* node);
  void deliver(const LoopbackCan* from, const CanFrame& frame);

  const Clock& clock_;
  LoopbackCan* nodes_[kLoopbackMaxNodes] = {};
  bool tx_full_ = false;
  std::uint32_t carried_ = 0;
};

class LoopbackCan final : public CanBus {
 public:
  /// fd_capable: the node sends and receives CAN FD frames.
  explicit LoopbackCan(LoopbackBus& bus, bool fd_capable = false) : bus_(bus), fd_(fd_capable) {}
  ~LoopbackCan() { close(); }
  LoopbackCan(const LoopbackCan&) = delete;
  LoopbackCan& operator=(const LoopbackCan&) = delete;

  /// Ok; IoError (kLoopbackMaxNodes nodes already open). Clears the queue,
  /// the stats, the counters and any injected state or link-down.
  CanStatus open() override;
  void close() override;
  /// Ok; Invalid (count > kCanMaxFilters, or filters == nullptr with count > 0).
  CanStatus set_filters(const CanFilter* filters, std::size_t count) override;
  /// Ok; NoFrame; Down (link down; the next call after set_link_down(false)
  /// recovers and returns NoFrame or a frame); NotOpen.
  CanStatus receive(TimedCanFrame& out) override;
  /// Ok; TxFull (bus set_tx_full); BusOff; Down; Invalid (validate_frame, or
  /// FD on a node without FD); NotOpen.
  CanStatus send(const CanFrame& frame) override;
  CanBusState state() const override;
  CanErrorCounters error_counters() const override { return counters_; }
  CanStats stats() const override { return stats_; }

  // --- fault injection, as a controller would report it -------------------
  /// New error counters; the state follows state_from_counters(). Counts one
  /// error frame.
  void inject_error_counters(CanErrorCounters counters);
  /// The controller reports bus-off (counts one error frame and one bus-off
  /// event). The node stays BusOff until restart().
  void inject_bus_off();
  /// The controller restarted after bus-off (or was reset): counters 0,
  /// ErrorActive.
  void restart();
  /// The interface goes down (true) or comes back (false).
  void set_link_down(bool down);

  /// Frames waiting in the receive queue.
  std::size_t pending() const { return count_; }

 private:
  friend class LoopbackBus;
  void accept_from_bus(const CanFrame& frame, std::uint64_t time_us);
  void set_state(CanBusState s);

  LoopbackBus& bus_;
  bool fd_;
  bool open_ = false;
  bool link_down_ = false;
  bool down_reported_ = false;
  CanBusState state_ = CanBusState::Stopped;
  CanErrorCounters counters_{};
  CanStats stats_{};
  CanFilter filters_[kCanMaxFilters] = {CanFilter{0, 0, false, false}, CanFilter{0, 0, true, false}};
  std::size_t filter_count_ = 2;  // default: every 11-bit and every 29-bit data frame
  TimedCanFrame queue_[kLoopbackRxCapacity] = {};
  std::size_t head_ = 0;   // oldest
  std::size_t count_ = 0;
};

}  // namespace betamu::drivers::loopback
