// The CAN HAL interface's rules, checked on the in-memory loopback driver.
#include <cstdint>
#include <cstring>

#include "betamu/drivers/loopback_can.hpp"
#include "betamu/hal/can.hpp"
#include "betamu/hal/loopback/manual_clock.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::hal;
using namespace betamu::hal::loopback;
using namespace betamu::drivers::loopback;

namespace {

CanFrame frame(std::uint32_t id, std::uint8_t len = 8, std::uint8_t fill = 0xA5) {
  CanFrame f;
  f.id = id;
  f.len = len;
  for (std::uint8_t i = 0; i < len && i < 64; ++i) f.data[i] = static_cast<std::uint8_t>(fill + i);
  return f;
}

}  // namespace

TEST_GROUP(LoopbackCan) {
  ManualClock clock{1000};
  LoopbackBus bus{clock};
  LoopbackCan a{bus};
  LoopbackCan b{bus};
  LoopbackCan c{bus};
  void setup() override {
    CHECK(a.open() == CanStatus::Ok);
    CHECK(b.open() == CanStatus::Ok);
    CHECK(c.open() == CanStatus::Ok);
  }
};

TEST(LoopbackCan, OwnMessageRuleOthersReceiveSenderDoesNot) {
  clock.set_us(5000);
  CHECK(a.send(frame(0x100)) == CanStatus::Ok);
  TimedCanFrame rx;
  CHECK(a.receive(rx) == CanStatus::NoFrame);
  CHECK(b.receive(rx) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0x100, rx.frame.id);
  UNSIGNED_LONGS_EQUAL(8, rx.frame.len);
  UNSIGNED_LONGS_EQUAL(0xA5 + 7, rx.frame.data[7]);
  UNSIGNED_LONGLONGS_EQUAL(5000, rx.time_us);
  CHECK(c.receive(rx) == CanStatus::Ok);
  CHECK(b.receive(rx) == CanStatus::NoFrame);
  UNSIGNED_LONGS_EQUAL(1, a.stats().tx_frames);
  UNSIGNED_LONGS_EQUAL(1, b.stats().rx_frames);
  UNSIGNED_LONGS_EQUAL(1, bus.frames_carried());
}

TEST(LoopbackCan, FramesArriveInOrder) {
  for (std::uint32_t i = 0; i < 40; ++i) {
    clock.advance_us(10);
    CHECK(a.send(frame(i)) == CanStatus::Ok);
  }
  TimedCanFrame rx;
  for (std::uint32_t i = 0; i < 40; ++i) {
    CHECK(b.receive(rx) == CanStatus::Ok);
    UNSIGNED_LONGS_EQUAL(i, rx.frame.id);
    UNSIGNED_LONGLONGS_EQUAL(1000 + 10 * (i + 1), rx.time_us);
  }
  CHECK(b.receive(rx) == CanStatus::NoFrame);
}

TEST(LoopbackCan, ExactIdFiltersPassOnlyListedIds) {
  const std::uint32_t ids[] = {0x100, 0x101, 0x130};
  CanFilter filters[3];
  CHECK(make_standard_id_filters(ids, 3, filters));
  CHECK(b.set_filters(filters, 3) == CanStatus::Ok);
  const std::uint32_t sent[] = {0x0FF, 0x100, 0x102, 0x101, 0x130, 0x131, 0x500};
  for (std::uint32_t id : sent) CHECK(a.send(frame(id)) == CanStatus::Ok);
  CanFrame ext = frame(0x100);
  ext.extended = true;  // same number, 29-bit: not a listed id
  CHECK(a.send(ext) == CanStatus::Ok);
  TimedCanFrame rx;
  const std::uint32_t expect[] = {0x100, 0x101, 0x130};
  for (std::uint32_t id : expect) {
    CHECK(b.receive(rx) == CanStatus::Ok);
    UNSIGNED_LONGS_EQUAL(id, rx.frame.id);
  }
  CHECK(b.receive(rx) == CanStatus::NoFrame);
  UNSIGNED_LONGS_EQUAL(5, b.stats().rx_dropped_filter);
  UNSIGNED_LONGS_EQUAL(8, c.stats().rx_dropped_filter + c.pending());  // default filters: c took all
  UNSIGNED_LONGS_EQUAL(8, c.pending());
}

TEST(LoopbackCan, InvertedAndMaskFilters) {
  const CanFilter not_0x1xx{0x100, 0x700, false, true};
  CHECK(b.set_filters(&not_0x1xx, 1) == CanStatus::Ok);
  const CanFilter range_0x11x{0x110, 0x7F0, false, false};
  CHECK(c.set_filters(&range_0x11x, 1) == CanStatus::Ok);
  const std::uint32_t sent[] = {0x100, 0x110, 0x11F, 0x200, 0x120, 0x7FF};
  for (std::uint32_t id : sent) CHECK(a.send(frame(id)) == CanStatus::Ok);
  TimedCanFrame rx;
  CHECK(b.receive(rx) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0x200, rx.frame.id);
  CHECK(b.receive(rx) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0x7FF, rx.frame.id);
  CHECK(b.receive(rx) == CanStatus::NoFrame);
  CHECK(c.receive(rx) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0x110, rx.frame.id);
  CHECK(c.receive(rx) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0x11F, rx.frame.id);
  CHECK(c.receive(rx) == CanStatus::NoFrame);
}

TEST(LoopbackCan, EmptyFilterListAcceptsNothing) {
  CHECK(b.set_filters(nullptr, 0) == CanStatus::Ok);
  CHECK(a.send(frame(0x100)) == CanStatus::Ok);
  TimedCanFrame rx;
  CHECK(b.receive(rx) == CanStatus::NoFrame);
  CHECK(b.set_filters(nullptr, 1) == CanStatus::Invalid);
  CanFilter many[kCanMaxFilters + 1];
  CHECK(b.set_filters(many, kCanMaxFilters + 1) == CanStatus::Invalid);
}

TEST(LoopbackCan, FullReceiveQueueCountsOverruns) {
  for (std::size_t i = 0; i < kLoopbackRxCapacity + 5; ++i) {
    CHECK(a.send(frame(static_cast<std::uint32_t>(i & 0x7FF))) == CanStatus::Ok);
  }
  UNSIGNED_LONGS_EQUAL(kLoopbackRxCapacity, b.pending());
  UNSIGNED_LONGS_EQUAL(5, b.stats().rx_overruns);
  TimedCanFrame rx;
  CHECK(b.receive(rx) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0, rx.frame.id);  // the oldest frames were kept
}

TEST(LoopbackCan, FullTransmitQueueDropsAndCountsWithoutBlocking) {
  bus.set_tx_full(true);
  CHECK(a.send(frame(0x200)) == CanStatus::TxFull);
  CHECK(a.send(frame(0x201)) == CanStatus::TxFull);
  UNSIGNED_LONGS_EQUAL(2, a.stats().tx_dropped_full);
  UNSIGNED_LONGS_EQUAL(0, a.stats().tx_frames);
  TimedCanFrame rx;
  CHECK(b.receive(rx) == CanStatus::NoFrame);
  bus.set_tx_full(false);
  CHECK(a.send(frame(0x200)) == CanStatus::Ok);
  CHECK(b.receive(rx) == CanStatus::Ok);
}

TEST(LoopbackCan, InvalidFramesAreRefusedAndNotCounted) {
  CHECK(a.send(frame(0x800)) == CanStatus::Invalid);  // not 11 bits
  CanFrame f = frame(0x100);
  f.len = 9;
  CHECK(a.send(f) == CanStatus::Invalid);
  f = frame(0x100, 12);
  f.fd = true;
  CHECK(a.send(f) == CanStatus::Invalid);  // a has no FD
  CanFrame ext = frame(0x1FFFFFFF);
  ext.extended = true;
  CHECK(a.send(ext) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(1, a.stats().tx_frames);
  UNSIGNED_LONGS_EQUAL(0, a.stats().tx_dropped_other + a.stats().tx_dropped_full);
}

TEST(LoopbackCan, FdFramesReachOnlyFdNodes) {
  LoopbackCan fd1(bus, true), fd2(bus, true);
  CHECK(fd1.open() == CanStatus::Ok);
  CHECK(fd2.open() == CanStatus::Ok);
  CanFrame f = frame(0x300, 64);
  f.fd = true;
  f.flags = 0x01;
  CHECK(fd1.send(f) == CanStatus::Ok);
  TimedCanFrame rx;
  CHECK(fd2.receive(rx) == CanStatus::Ok);
  CHECK(rx.frame.fd);
  UNSIGNED_LONGS_EQUAL(64, rx.frame.len);
  UNSIGNED_LONGS_EQUAL(static_cast<std::uint8_t>(0xA5 + 63), rx.frame.data[63]);
  CHECK(a.receive(rx) == CanStatus::NoFrame);
  UNSIGNED_LONGS_EQUAL(1, a.stats().rx_errors);
}

TEST(LoopbackCan, ErrorCountersMoveTheState) {
  CHECK(a.state() == CanBusState::ErrorActive);
  a.inject_error_counters({96, 0});
  CHECK(a.state() == CanBusState::ErrorWarning);
  a.inject_error_counters({100, 128});
  CHECK(a.state() == CanBusState::ErrorPassive);
  UNSIGNED_LONGS_EQUAL(128, a.error_counters().rx);
  a.inject_error_counters({10, 5});
  CHECK(a.state() == CanBusState::ErrorActive);
  UNSIGNED_LONGS_EQUAL(3, a.stats().error_frames);
  UNSIGNED_LONGS_EQUAL(3, a.stats().state_changes);
}

TEST(LoopbackCan, BusOffStopsTrafficUntilRestart) {
  a.inject_bus_off();
  CHECK(a.state() == CanBusState::BusOff);
  UNSIGNED_LONGS_EQUAL(1, a.stats().bus_off_events);
  CHECK(a.send(frame(0x200)) == CanStatus::BusOff);
  UNSIGNED_LONGS_EQUAL(1, a.stats().tx_dropped_other);
  CHECK(b.send(frame(0x100)) == CanStatus::Ok);
  TimedCanFrame rx;
  CHECK(a.receive(rx) == CanStatus::NoFrame);  // off the bus
  a.inject_error_counters({0, 0});               // counters alone do not end bus-off
  CHECK(a.state() == CanBusState::BusOff);
  a.restart();
  CHECK(a.state() == CanBusState::ErrorActive);
  CHECK(a.send(frame(0x200)) == CanStatus::Ok);
  CHECK(b.receive(rx) == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0x200, rx.frame.id);
}

TEST(LoopbackCan, LinkDownAndBackRecoversWithoutReopen) {
  a.set_link_down(true);
  TimedCanFrame rx;
  CHECK(a.receive(rx) == CanStatus::Down);
  CHECK(a.receive(rx) == CanStatus::Down);
  CHECK(a.state() == CanBusState::Stopped);
  CHECK(a.send(frame(0x200)) == CanStatus::Down);
  UNSIGNED_LONGS_EQUAL(1, a.stats().link_down_events);
  a.set_link_down(false);
  CHECK(a.receive(rx) == CanStatus::NoFrame);
  UNSIGNED_LONGS_EQUAL(1, a.stats().recoveries);
  CHECK(a.state() == CanBusState::ErrorActive);
  CHECK(b.send(frame(0x101)) == CanStatus::Ok);
  CHECK(a.receive(rx) == CanStatus::Ok);
}

TEST(LoopbackCan, NotOpenAndCloseRules) {
  LoopbackCan d(bus);
  TimedCanFrame rx;
  CHECK(d.receive(rx) == CanStatus::NotOpen);
  CHECK(d.send(frame(1)) == CanStatus::NotOpen);
  CHECK(d.state() == CanBusState::Stopped);
  UNSIGNED_LONGS_EQUAL(3, bus.node_count());
  CHECK(d.open() == CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(4, bus.node_count());
  d.close();
  d.close();
  UNSIGNED_LONGS_EQUAL(3, bus.node_count());
  CHECK(a.send(frame(1)) == CanStatus::Ok);
  CHECK(d.receive(rx) == CanStatus::NotOpen);
}

TEST(LoopbackCan, NodeLimit) {
  LoopbackCan extra[kLoopbackMaxNodes - 3] = {LoopbackCan{bus}, LoopbackCan{bus}, LoopbackCan{bus},
                                              LoopbackCan{bus}, LoopbackCan{bus}};
  for (LoopbackCan& n : extra) CHECK(n.open() == CanStatus::Ok);
  LoopbackCan one_too_many(bus);
  CHECK(one_too_many.open() == CanStatus::IoError);
}

TEST_GROUP(CanHelpers){};

TEST(CanHelpers, ValidateFrame) {
  CanFrame f;
  f.id = 0x7FF;
  CHECK(validate_frame(f) == CanStatus::Ok);
  f.id = 0x800;
  CHECK(validate_frame(f) == CanStatus::Invalid);
  f.extended = true;
  CHECK(validate_frame(f) == CanStatus::Ok);
  f.id = 0x20000000;
  CHECK(validate_frame(f) == CanStatus::Invalid);
  f = CanFrame{};
  f.fd = true;
  const std::uint8_t good[] = {0, 8, 12, 16, 20, 24, 32, 48, 64};
  for (std::uint8_t len : good) {
    f.len = len;
    CHECK(validate_frame(f) == CanStatus::Ok);
  }
  const std::uint8_t bad[] = {9, 13, 33, 65};
  for (std::uint8_t len : bad) {
    f.len = len;
    CHECK(validate_frame(f) == CanStatus::Invalid);
  }
}

TEST(CanHelpers, StateFromCounters) {
  CHECK(state_from_counters({95, 95}) == CanBusState::ErrorActive);
  CHECK(state_from_counters({96, 0}) == CanBusState::ErrorWarning);
  CHECK(state_from_counters({0, 96}) == CanBusState::ErrorWarning);
  CHECK(state_from_counters({127, 128}) == CanBusState::ErrorPassive);
  CHECK(state_from_counters({255, 0}) == CanBusState::ErrorPassive);
  CHECK(state_from_counters({256, 0}) == CanBusState::BusOff);
}

TEST(CanHelpers, StandardIdFilters) {
  const std::uint32_t ids[] = {0x100, 0x7FF};
  CanFilter out[2];
  CHECK(make_standard_id_filters(ids, 2, out));
  CanFrame f;
  f.id = 0x100;
  CHECK(out[0].matches(f));
  CHECK_FALSE(out[1].matches(f));
  f.remote = true;
  CHECK_FALSE(out[0].matches(f));
  const std::uint32_t bad[] = {0x800};
  CHECK_FALSE(make_standard_id_filters(bad, 1, out));
  STRCMP_EQUAL("tx-full", to_string(CanStatus::TxFull));
  STRCMP_EQUAL("bus-off", to_string(CanBusState::BusOff));
}
