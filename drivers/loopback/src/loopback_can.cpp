#include "betamu/drivers/loopback_can.hpp"

namespace betamu::drivers::loopback {

std::size_t LoopbackBus::node_count() const {
  std::size_t n = 0;
  for (const LoopbackCan* node : nodes_) n += node != nullptr ? 1u : 0u;
  return n;
}

bool LoopbackBus::attach(LoopbackCan* node) {
  for (LoopbackCan*& slot : nodes_) {
    if (slot == node) return true;
  }
  for (LoopbackCan*& slot : nodes_) {
    if (slot == nullptr) {
      slot = node;
      return true;
    }
  }
  return false;
}

void LoopbackBus::detach(const LoopbackCan* node) {
  for (LoopbackCan*& slot : nodes_) {
    if (slot == node) slot = nullptr;
  }
}

void LoopbackBus::deliver(const LoopbackCan* from, const CanFrame& frame) {
  ++carried_;
  const std::uint64_t t = clock_.now_us();
  for (LoopbackCan* node : nodes_) {
    if (node != nullptr && node != from) node->accept_from_bus(frame, t);
  }
}

CanStatus LoopbackCan::open() {
  close();
  if (!bus_.attach(this)) return CanStatus::IoError;
  open_ = true;
  link_down_ = false;
  down_reported_ = false;
  counters_ = {};
  stats_ = {};
  head_ = 0;
  count_ = 0;
  state_ = CanBusState::ErrorActive;
  return CanStatus::Ok;
}

void LoopbackCan::close() {
  if (open_) bus_.detach(this);
  open_ = false;
  state_ = CanBusState::Stopped;
  count_ = 0;
}

CanStatus LoopbackCan::set_filters(const CanFilter* filters, std::size_t count) {
  if (count > kCanMaxFilters || (filters == nullptr && count > 0)) return CanStatus::Invalid;
  for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  return CanStatus::Ok;
}

CanBusState LoopbackCan::state() const {
  if (!open_ || link_down_) return CanBusState::Stopped;
  return state_;
}

void LoopbackCan::set_state(CanBusState s) {
  if (s != state_) {
    ++stats_.state_changes;
    if (s == CanBusState::BusOff) ++stats_.bus_off_events;
  }
  state_ = s;
}

CanStatus LoopbackCan::receive(TimedCanFrame& out) {
  if (!open_) return CanStatus::NotOpen;
  if (link_down_) {
    if (!down_reported_) {
      ++stats_.link_down_events;
      down_reported_ = true;
    }
    return CanStatus::Down;
  }
  if (down_reported_) {  // the link came back: recovered
    down_reported_ = false;
    ++stats_.recoveries;
  }
  if (count_ == 0) return CanStatus::NoFrame;
  out = queue_[head_];
  head_ = (head_ + 1) % kLoopbackRxCapacity;
  --count_;
  ++stats_.rx_frames;
  return CanStatus::Ok;
}

CanStatus LoopbackCan::send(const CanFrame& frame) {
  if (!open_) return CanStatus::NotOpen;
  if (validate_frame(frame) != CanStatus::Ok || (frame.fd && !fd_)) return CanStatus::Invalid;
  if (link_down_) {
    ++stats_.tx_dropped_other;
    return CanStatus::Down;
  }
  if (state_ == CanBusState::BusOff) {
    ++stats_.tx_dropped_other;
    return CanStatus::BusOff;
  }
  if (bus_.tx_full()) {
    ++stats_.tx_dropped_full;
    return CanStatus::TxFull;
  }
  ++stats_.tx_frames;
  bus_.deliver(this, frame);
  return CanStatus::Ok;
}

void LoopbackCan::accept_from_bus(const CanFrame& frame, std::uint64_t time_us) {
  if (link_down_ || state_ == CanBusState::BusOff) return;  // off the bus: sees nothing
  if (frame.fd && !fd_) {
    ++stats_.rx_errors;
    return;
  }
  if (!any_filter_matches(filters_, filter_count_, frame)) {
    ++stats_.rx_dropped_filter;
    return;
  }
  if (count_ == kLoopbackRxCapacity) {
    ++stats_.rx_overruns;
    return;
  }
  TimedCanFrame& slot = queue_[(head_ + count_) % kLoopbackRxCapacity];
  slot.time_us = time_us;
  slot.frame = frame;
  ++count_;
}

void LoopbackCan::inject_error_counters(CanErrorCounters counters) {
  ++stats_.error_frames;
  counters_ = counters;
  if (state_ != CanBusState::BusOff || counters.tx > 255) set_state(state_from_counters(counters));
}

void LoopbackCan::inject_bus_off() {
  ++stats_.error_frames;
  counters_.tx = 256;
  set_state(CanBusState::BusOff);
}

void LoopbackCan::restart() {
  counters_ = {};
  set_state(CanBusState::ErrorActive);
}

void LoopbackCan::set_link_down(bool down) { link_down_ = down; }

}  // namespace betamu::drivers::loopback
