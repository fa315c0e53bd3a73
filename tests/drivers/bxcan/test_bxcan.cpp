// The bxCAN driver (drivers/bxcan) against the register-level model of the
// peripheral (bxcan_model.hpp): the register sequences of open(), the
// filters, transmit and receive paths and error handling, checked by the
// model's RM0090 rules (violations) and by what reaches the "bus".
#include <cstdint>
#include <vector>

#include "betamu/drivers/bxcan.hpp"
#include "betamu/drivers/spsc_ring.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "bxcan_fixture.hpp"
#include "bxcan_model.hpp"

#include <CppUTest/TestHarness.h>

namespace bx = betamu::drivers::bxcan;
namespace hal = betamu::hal;
namespace proto = betamu::protocol;
using betamu::test::BxCanModel;
using betamu::test::FakeClock;
using betamu::test::kMatrixCount;
using betamu::test::kMatrixIds;
using betamu::test::ModelIo;

namespace {

using ModelDriver = bx::Driver<ModelIo>;

hal::CanFrame frame(std::uint32_t id, std::uint8_t len, std::uint8_t seed, bool ext = false) {
  hal::CanFrame f;
  f.id = id;
  f.len = len;
  f.extended = ext;
  for (std::uint8_t i = 0; i < len; ++i) f.data[i] = static_cast<std::uint8_t>(seed + 17 * i);
  return f;
}

bool same(const hal::CanFrame& a, const hal::CanFrame& b) {
  if (a.id != b.id || a.len != b.len || a.extended != b.extended || a.remote != b.remote) return false;
  for (std::uint8_t i = 0; i < a.len && i < 8; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

/// Calls the driver's interrupt handlers while the model raises their lines
/// (bounded, as the NVIC would re-enter a level-triggered line).
void service_irqs(BxCanModel& m, ModelDriver& d) {
  for (int i = 0; i < 16; ++i) {
    bool any = false;
    for (std::uint32_t f = 0; f < 2; ++f) {
      if (m.rx_irq(f)) {
        d.on_rx_irq(f);
        any = true;
      }
    }
    if (m.sce_irq()) {
      d.on_sce_irq();
      any = true;
    }
    if (m.tx_irq()) {
      d.on_tx_irq();
      any = true;
    }
    if (!any) return;
  }
}

}  // namespace

// --- bit timing -----------------------------------------------------------------

TEST_GROUP(BxCanTiming){};

TEST(BxCanTiming, ecu_500k_from_42mhz_is_exact_with_sample_point_857_permille) {
  constexpr bx::BitTiming t = betamu::test::kTiming500k;
  UNSIGNED_LONGS_EQUAL(6, t.prescaler);
  UNSIGNED_LONGS_EQUAL(11, t.tseg1);
  UNSIGNED_LONGS_EQUAL(2, t.tseg2);
  UNSIGNED_LONGS_EQUAL(2, t.sjw);
  UNSIGNED_LONGS_EQUAL(14, t.quanta());
  UNSIGNED_LONGS_EQUAL(500000, t.bitrate());
  CHECK(t.exact(500000));
  UNSIGNED_LONGS_EQUAL(857, t.sample_point_permille());
  // SJW-1 = 1, TS2-1 = 1, TS1-1 = 10, BRP = 5.
  UNSIGNED_LONGS_EQUAL(0x011A0005u, bx::btr(t));
}

TEST(BxCanTiming, other_rates_and_clocks) {
  // 250 kbit/s from 42 MHz: 168 clocks per bit; 87.5 % exactly needs 8 tq
  // (24 tq would need BS1 = 20 > 16).
  constexpr bx::BitTiming t250 = bx::compute_bit_timing(42000000u, 250000u);
  CHECK(t250.exact(250000u));
  UNSIGNED_LONGS_EQUAL(875, t250.sample_point_permille());
  UNSIGNED_LONGS_EQUAL(21, t250.prescaler);
  UNSIGNED_LONGS_EQUAL(8, t250.quanta());
  // 1 Mbit/s: 42 clocks per bit: 14 tq (85.7 %) beats 21 tq (81 %, BS1 <= 16).
  constexpr bx::BitTiming t1m = bx::compute_bit_timing(42000000u, 1000000u);
  CHECK(t1m.exact(1000000u));
  UNSIGNED_LONGS_EQUAL(14, t1m.quanta());
  // 500 kbit/s from 45 MHz (APB1 of a 180 MHz F429): 90 clocks = 6 x 15 tq.
  constexpr bx::BitTiming t45 = bx::compute_bit_timing(45000000u, 500000u);
  CHECK(t45.exact(500000u));
  UNSIGNED_LONGS_EQUAL(866, t45.sample_point_permille());
  // No exact timing: invalid, and open() refuses it.
  constexpr bx::BitTiming bad = bx::compute_bit_timing(42000000u, 333333u);
  CHECK_FALSE(bx::timing_valid(bad));
  UNSIGNED_LONGS_EQUAL(0, bad.bitrate());
}

// --- the SPSC ring ----------------------------------------------------------------

TEST_GROUP(SpscRing){};

TEST(SpscRing, fifo_order_full_and_wrap_around) {
  betamu::drivers::SpscRing<std::uint32_t, 4> r;
  std::uint32_t v = 0;
  CHECK_FALSE(r.pop(v));
  for (std::uint32_t round = 0; round < 10; ++round) {  // indices wrap many times
    for (std::uint32_t i = 0; i < 4; ++i) CHECK(r.push(round * 10 + i));
    CHECK_FALSE(r.push(99));
    UNSIGNED_LONGS_EQUAL(4, r.size());
    for (std::uint32_t i = 0; i < 4; ++i) {
      CHECK(r.pop(v));
      UNSIGNED_LONGS_EQUAL(round * 10 + i, v);
    }
    CHECK_FALSE(r.pop(v));
  }
}

// --- the model's own rules (a wrong sequence is caught) ---------------------------

TEST_GROUP(BxCanModelRules) {
  BxCanModel m;
  void write(volatile std::uint32_t& reg, std::uint32_t v) { m.write(m.offset_of(&reg), v); }
  std::uint32_t read(const volatile std::uint32_t& reg) { return m.read(m.offset_of(&reg)); }
};

TEST(BxCanModelRules, reset_values_and_sleep_after_reset) {
  CHECK(m.mode() == BxCanModel::Mode::Sleep);
  UNSIGNED_LONGS_EQUAL(bx::kMsrResetValue, read(m.regs()->MSR));
  UNSIGNED_LONGS_EQUAL(bx::kTsrResetValue, read(m.regs()->TSR));
  UNSIGNED_LONGS_EQUAL(bx::kFmrResetValue, read(m.regs()->FMR));
}

TEST(BxCanModelRules, btr_written_before_inak_is_a_violation_and_ignored) {
  write(m.regs()->MCR, bx::kMcrInrq);  // SLEEP cleared, INRQ set, no wait for INAK
  write(m.regs()->BTR, bx::btr(betamu::test::kTiming500k));
  UNSIGNED_LONGS_EQUAL(1, m.violations().size());
  UNSIGNED_LONGS_EQUAL(bx::kBtrResetValue, m.regs()->BTR);
}

TEST(BxCanModelRules, inrq_with_sleep_still_set_never_acknowledges) {
  write(m.regs()->MCR, bx::kMcrInrq | bx::kMcrSleep);
  for (int i = 0; i < 10; ++i) (void)read(m.regs()->MSR);
  UNSIGNED_LONGS_EQUAL(bx::kMsrSlak, read(m.regs()->MSR) & (bx::kMsrInak | bx::kMsrSlak));
}

TEST(BxCanModelRules, mailbox_data_written_after_txrq_is_a_violation) {
  write(m.regs()->tx[0].TIR, bx::filter32_std(0x123) | bx::kIrTxrq);
  write(m.regs()->tx[0].TDLR, 0x11223344u);
  UNSIGNED_LONGS_EQUAL(1, m.violations().size());
  UNSIGNED_LONGS_EQUAL(0, read(m.regs()->TSR) & bx::tsr_tme(0));
  UNSIGNED_LONGS_EQUAL(1, (read(m.regs()->TSR) >> bx::kTsrCodeShift) & 3u);
}

TEST(BxCanModelRules, filter_mode_without_finit_is_a_violation) {
  write(m.regs()->FMR, 0);  // leave filter init
  write(m.regs()->FM1R, 1);
  write(m.regs()->FA1R, 1);
  write(m.regs()->filter[0].FR1, 0x1234);
  UNSIGNED_LONGS_EQUAL(2, m.violations().size());
}

TEST(BxCanModelRules, without_abom_bus_off_lasts_until_software_toggles_inrq) {
  write(m.regs()->MCR, bx::kMcrInrq);
  while ((read(m.regs()->MSR) & bx::kMsrInak) == 0u) {}
  write(m.regs()->MCR, 0);
  while ((read(m.regs()->MSR) & bx::kMsrInak) != 0u) {}
  m.tx_errors(32);
  CHECK(read(m.regs()->ESR) & bx::kEsrBoff);
  m.recessive_sequences(1000);
  CHECK(read(m.regs()->ESR) & bx::kEsrBoff);  // still bus-off
  write(m.regs()->MCR, bx::kMcrInrq);
  write(m.regs()->MCR, 0);
  m.recessive_sequences(128);
  UNSIGNED_LONGS_EQUAL(0, read(m.regs()->ESR) & bx::kEsrBoff);
}

// --- the driver on the model ----------------------------------------------------

TEST_GROUP(BxCan) {
  BxCanModel m;
  FakeClock clock{1000};
  ModelDriver driver{m.regs(), clock, betamu::test::board_config(), ModelIo{&m}};
  ModelDriver* d = &driver;
  void setup() override { m.require_tx_lock = true; }
  void matrix_filters() {
    hal::CanFilter f[kMatrixCount];
    CHECK(hal::make_standard_id_filters(kMatrixIds, kMatrixCount, f));
    CHECK(d->set_filters(f, kMatrixCount) == hal::CanStatus::Ok);
  }
  void open_ok() {
    CHECK(d->open() == hal::CanStatus::Ok);
    STRCMP_EQUAL("", m.violations_text().c_str());
  }
};

TEST(BxCan, open_leaves_sleep_handshakes_init_and_reaches_normal_mode) {
  m.ack_polls = 7;
  open_ok();
  CHECK(m.mode() == BxCanModel::Mode::Normal);
  UNSIGNED_LONGS_EQUAL(bx::btr(betamu::test::kTiming500k), m.regs()->BTR);
  const std::uint32_t mcr = m.regs()->MCR;
  CHECK((mcr & bx::kMcrAbom) != 0u);
  CHECK((mcr & bx::kMcrTxfp) != 0u);
  CHECK((mcr & (bx::kMcrSleep | bx::kMcrInrq | bx::kMcrNart)) == 0u);
  CHECK((m.regs()->IER & (bx::kIerFmpie0 | bx::kIerFmpie1 | bx::kIerBofie | bx::kIerErrie)) ==
        (bx::kIerFmpie0 | bx::kIerFmpie1 | bx::kIerBofie | bx::kIerErrie));
  CHECK(d->state() == hal::CanBusState::ErrorActive);
  // Every configuration write happened in initialization mode; the last
  // write of all is the MCR that leaves it.
  bool btr_in_init = false;
  for (const auto& w : m.writes()) {
    if (w.offset == 0x01C) btr_in_init = w.mode == BxCanModel::Mode::Init;
  }
  CHECK(btr_in_init);
  UNSIGNED_LONGS_EQUAL(0x000, m.writes().back().offset);
}

TEST(BxCan, open_times_out_when_init_is_never_acknowledged) {
  m.ack_polls = 1000000;  // more than the driver's bounded wait
  CHECK(d->open() == hal::CanStatus::IoError);
  CHECK(d->state() == hal::CanBusState::Stopped);
  CHECK(d->send(frame(0x200, 8, 1)) == hal::CanStatus::NotOpen);
}

TEST(BxCan, open_fails_when_the_bus_never_goes_recessive) {
  m.bus_idle = false;  // stuck dominant: INAK stays 1
  CHECK(d->open() == hal::CanStatus::IoError);
  CHECK(m.mode() == BxCanModel::Mode::Init);
  STRCMP_EQUAL("", m.violations_text().c_str());
}

TEST(BxCan, open_refuses_a_config_without_timing) {
  // The timing comes from the board's clock: a default Config has none.
  ModelDriver bare(m.regs(), clock, bx::Config{}, ModelIo{&m});
  CHECK_FALSE(bx::timing_valid(bx::Config{}.timing));
  CHECK(bare.open() == hal::CanStatus::Invalid);
  UNSIGNED_LONGS_EQUAL(0, m.writes().size());
}

TEST(BxCan, open_refuses_an_invalid_timing) {
  bx::Config c;
  c.timing = bx::compute_bit_timing(42000000u, 333333u);
  ModelDriver bad(m.regs(), clock, c, ModelIo{&m});
  CHECK(bad.open() == hal::CanStatus::Invalid);
  UNSIGNED_LONGS_EQUAL(0, m.writes().size());
}

TEST(BxCan, matrix_filters_use_two_list_banks_one_per_fifo) {
  matrix_filters();
  UNSIGNED_LONGS_EQUAL(2, d->filter_banks_used());
  open_ok();
  UNSIGNED_LONGS_EQUAL(0x3u, m.regs()->FA1R);
  UNSIGNED_LONGS_EQUAL(0x3u, m.regs()->FM1R & 0x3u);   // list mode
  UNSIGNED_LONGS_EQUAL(0x0u, m.regs()->FS1R & 0x3u);   // 16-bit scale
  UNSIGNED_LONGS_EQUAL(0x2u, m.regs()->FFA1R & 0x3u);  // bank 1 -> FIFO 1
  CHECK_FALSE(m.filter_init());
  // Bank 0: IMU, steering, wheel speeds; bank 1: motor currents, ground speed.
  UNSIGNED_LONGS_EQUAL((0x101u << 21) | (0x100u << 5), m.regs()->filter[0].FR1);
  for (std::size_t i = 0; i < kMatrixCount; ++i) {
    LONGS_EQUAL(i < 4 ? 0 : 1, m.deliver(frame(kMatrixIds[i], 8, 3)));
  }
  LONGS_EQUAL(-1, m.deliver(frame(0x102, 8, 3)));
  LONGS_EQUAL(-1, m.deliver(frame(0x200, 8, 3)));
  LONGS_EQUAL(-1, m.deliver(frame(0x100, 8, 3, true)));  // extended 0x100
  hal::CanFrame rtr = frame(0x100, 0, 0);
  rtr.remote = true;
  LONGS_EQUAL(-1, m.deliver(rtr));
}

TEST(BxCan, default_filter_accepts_every_data_frame) {
  open_ok();
  LONGS_EQUAL(0, m.deliver(frame(0x7FF, 1, 1)));
  LONGS_EQUAL(0, m.deliver(frame(0x1ABCDEF0, 2, 1, true)));
  hal::CanFrame rtr = frame(0x100, 0, 0);
  rtr.remote = true;
  LONGS_EQUAL(-1, m.deliver(rtr));
}

TEST(BxCan, masked_and_extended_filters_take_32_bit_mask_banks) {
  const hal::CanFilter f[] = {{0x100, 0x7F0, false, false}, {0x18DAF100, 0x1FFFFF00, true, false},
                              {0x300, 0x7FF, false, false}};
  CHECK(d->set_filters(f, 3) == hal::CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(3, d->filter_banks_used());
  open_ok();
  LONGS_EQUAL(0, m.deliver(frame(0x300, 1, 1)));        // list bank 0 -> FIFO 0
  LONGS_EQUAL(1, m.deliver(frame(0x10F, 1, 1)));        // mask bank 1 -> FIFO 1
  LONGS_EQUAL(-1, m.deliver(frame(0x110, 1, 1)));
  LONGS_EQUAL(0, m.deliver(frame(0x18DAF1AB, 1, 1, true)));  // mask bank 2 -> FIFO 0
  LONGS_EQUAL(-1, m.deliver(frame(0x18DAF2AB, 1, 1, true)));
  LONGS_EQUAL(-1, m.deliver(frame(0x0AB, 1, 1)));
}

TEST(BxCan, filters_changed_while_open_go_through_filter_init) {
  open_ok();
  matrix_filters();
  STRCMP_EQUAL("", m.violations_text().c_str());
  CHECK_FALSE(m.filter_init());
  LONGS_EQUAL(0, m.deliver(frame(proto::kIdImu, 8, 1)));
  LONGS_EQUAL(-1, m.deliver(frame(0x7FF, 8, 1)));
  CHECK(d->set_filters(nullptr, 0) == hal::CanStatus::Ok);  // nothing accepted
  UNSIGNED_LONGS_EQUAL(0, m.regs()->FA1R);
  LONGS_EQUAL(-1, m.deliver(frame(proto::kIdImu, 8, 1)));
}

TEST(BxCan, filter_errors) {
  const hal::CanFilter inv[] = {{0x100, 0x7FF, false, true}};
  CHECK(d->set_filters(inv, 1) == hal::CanStatus::Unsupported);
  hal::CanFilter many[15];
  for (std::uint32_t i = 0; i < 15; ++i) many[i] = hal::CanFilter{i, 0x700, false, false};
  CHECK(d->set_filters(many, 15) == hal::CanStatus::Invalid);  // 14 banks for CAN1
  CHECK(d->set_filters(nullptr, 1) == hal::CanStatus::Invalid);
  const hal::CanFilter big[] = {{0x800, 0x7FF, false, false}};
  CHECK(d->set_filters(big, 1) == hal::CanStatus::Invalid);
  // 14 banks x 4 exact ids: the 32 filters the interface allows fit in 8 banks.
  hal::CanFilter exact[hal::kCanMaxFilters];
  for (std::uint32_t i = 0; i < hal::kCanMaxFilters; ++i) exact[i] = hal::CanFilter{0x400 + i, 0x7FF};
  CHECK(d->set_filters(exact, hal::kCanMaxFilters) == hal::CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(8, d->filter_banks_used());
}

TEST(BxCan, rx_interrupt_empties_both_fifos_into_the_ring_in_order) {
  matrix_filters();
  open_ok();
  const hal::CanFrame a = frame(proto::kIdImu, 8, 10);
  const hal::CanFrame b = frame(proto::kIdSteering, 6, 20);
  const hal::CanFrame c = frame(proto::kIdMotorCurrentFront, 8, 30);
  LONGS_EQUAL(0, m.deliver(a));
  LONGS_EQUAL(0, m.deliver(b));
  LONGS_EQUAL(1, m.deliver(c));
  CHECK(m.rx_irq(0));
  CHECK(m.rx_irq(1));
  clock.now = 5000;
  service_irqs(m, *d);
  CHECK_FALSE(m.rx_irq(0));
  CHECK_FALSE(m.rx_irq(1));
  UNSIGNED_LONGS_EQUAL(0, m.fifo_level(0));
  hal::TimedCanFrame out;
  CHECK(d->receive(out) == hal::CanStatus::Ok);
  CHECK(same(out.frame, a));
  UNSIGNED_LONGS_EQUAL(5000, out.time_us);
  CHECK(d->receive(out) == hal::CanStatus::Ok);
  CHECK(same(out.frame, b));
  CHECK(d->receive(out) == hal::CanStatus::Ok);
  CHECK(same(out.frame, c));
  CHECK(d->receive(out) == hal::CanStatus::NoFrame);
  UNSIGNED_LONGS_EQUAL(3, d->stats().rx_frames);
  UNSIGNED_LONGS_EQUAL(0, d->stats().rx_overruns);
  STRCMP_EQUAL("", m.violations_text().c_str());
}

TEST(BxCan, extended_and_remote_frames_are_received_as_such) {
  open_ok();  // default filter: every data frame
  const hal::CanFrame e = frame(0x1ABCDEF0, 3, 5, true);
  m.deliver(e);
  service_irqs(m, *d);
  hal::TimedCanFrame out;
  CHECK(d->receive(out) == hal::CanStatus::Ok);
  CHECK(same(out.frame, e));
}

TEST(BxCan, hardware_fifo_overrun_and_full_ring_are_counted) {
  open_ok();
  for (int i = 0; i < 4; ++i) m.deliver(frame(0x100, 8, static_cast<std::uint8_t>(i)));
  CHECK(m.regs()->RF0R & bx::kRfFovr);
  service_irqs(m, *d);
  UNSIGNED_LONGS_EQUAL(1, d->stats().rx_overruns);
  CHECK_FALSE(m.regs()->RF0R & bx::kRfFovr);
  // Fill the ring (64) and one more without the task reading.
  for (std::uint32_t i = 3; i < ModelDriver::kRxRingSize + 1; ++i) {
    m.deliver(frame(0x100, 8, static_cast<std::uint8_t>(i)));
    service_irqs(m, *d);
  }
  UNSIGNED_LONGS_EQUAL(2, d->stats().rx_overruns);
  hal::TimedCanFrame out;
  std::uint32_t n = 0;
  while (d->receive(out) == hal::CanStatus::Ok) ++n;
  UNSIGNED_LONGS_EQUAL(ModelDriver::kRxRingSize, n);
}

TEST(BxCan, send_fills_three_mailboxes_in_request_order_then_queues) {
  open_ok();
  CHECK((m.regs()->IER & bx::kIerTmeie) != 0u);  // the transmit-complete interrupt is on
  const hal::CanFrame f1 = frame(0x300, 8, 1);
  const hal::CanFrame f2 = frame(0x200, 8, 2);  // lower id: would win by identifier
  hal::CanFrame f3 = frame(0x1FFFFFFF, 5, 3, true);
  CHECK(d->send(f1) == hal::CanStatus::Ok);
  CHECK(d->send(f2) == hal::CanStatus::Ok);
  CHECK(d->send(f3) == hal::CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0, d->tx_queued());
  const hal::CanFrame f4 = frame(0x201, 8, 4);
  CHECK(d->send(f4) == hal::CanStatus::Ok);  // every mailbox pending: queued
  UNSIGNED_LONGS_EQUAL(1, d->tx_queued());
  std::vector<hal::CanFrame> wire = m.transmit_pending();
  UNSIGNED_LONGS_EQUAL(3, wire.size());
  CHECK(same(wire[0], f1));  // TXFP: chronological
  CHECK(same(wire[1], f2));
  CHECK(same(wire[2], f3));
  CHECK_TRUE(m.tx_irq());
  d->on_tx_irq();  // reaps RQCP (the line drops) and moves the queued frame in
  CHECK_FALSE(m.tx_irq());
  UNSIGNED_LONGS_EQUAL(0, d->tx_queued());
  wire = m.transmit_pending();
  UNSIGNED_LONGS_EQUAL(1, wire.size());
  CHECK(same(wire[0], f4));
  const hal::CanStats s = d->stats();
  UNSIGNED_LONGS_EQUAL(4, s.tx_frames);
  UNSIGNED_LONGS_EQUAL(0, s.tx_dropped_full);
  UNSIGNED_LONGS_EQUAL(1, d->tx_queue_peak());
  STRCMP_EQUAL("", m.violations_text().c_str());
}

// The control task's tick on the ECU: BETA_MU, OBSERVER_STATE, FRICTION_DETAIL
// fill the three mailboxes, BETAMU_INFO (and a fifth frame here) waits; each
// frame's transmission frees a mailbox, the transmit interrupt moves the next
// queued frame in, and the bus sees every frame in the order it was sent.
TEST(BxCan, the_fourth_frame_goes_out_when_a_mailbox_frees_in_order) {
  open_ok();
  const hal::CanFrame f[5] = {frame(0x200, 8, 1), frame(0x201, 8, 2), frame(0x203, 8, 3),
                              frame(0x202, 8, 4), frame(0x1FF, 8, 5)};
  for (const hal::CanFrame& x : f) CHECK(d->send(x) == hal::CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(2, d->tx_queued());
  std::vector<hal::CanFrame> wire;
  for (int i = 0; i < 10; ++i) {
    hal::CanFrame out;
    if (!m.transmit_one(out)) break;  // one frame's bus time
    wire.push_back(out);
    if (wire.size() == 1) {
      // One mailbox free, the fourth frame still queued until the interrupt runs.
      UNSIGNED_LONGS_EQUAL(2, d->tx_queued());
      UNSIGNED_LONGS_EQUAL(bx::tsr_tme(0), m.read(0x008) & bx::kTsrTmeAll);
    }
    service_irqs(m, *d);
    if (wire.size() == 1) UNSIGNED_LONGS_EQUAL(1, d->tx_queued());  // moved into mailbox 0
  }
  UNSIGNED_LONGS_EQUAL(5, wire.size());
  for (int i = 0; i < 5; ++i) CHECK_TEXT(same(wire[static_cast<std::size_t>(i)], f[i]), std::to_string(i).c_str());
  UNSIGNED_LONGS_EQUAL(0, d->tx_queued());
  UNSIGNED_LONGS_EQUAL(5, d->stats().tx_frames);
  STRCMP_EQUAL("", m.violations_text().c_str());
}

// Bounded: three mailboxes and kTxQueueSize queued frames are accepted; the
// next frame is refused at once (TxFull), counted, and nothing already
// accepted is lost or reordered; once the bus drains, frames go again.
TEST(BxCan, a_full_tx_queue_refuses_the_frame_at_once_and_counts_it) {
  open_ok();
  const std::uint32_t accepted = 3u + ModelDriver::kTxQueueSize;
  for (std::uint32_t i = 0; i < accepted; ++i) {
    CHECK(d->send(frame(0x400 + i, 8, static_cast<std::uint8_t>(i))) == hal::CanStatus::Ok);
  }
  UNSIGNED_LONGS_EQUAL(ModelDriver::kTxQueueSize, d->tx_queued());
  const std::size_t writes = m.writes().size();
  CHECK(d->send(frame(0x7FF, 8, 99)) == hal::CanStatus::TxFull);
  CHECK(d->send(frame(0x7FE, 8, 98)) == hal::CanStatus::TxFull);
  UNSIGNED_LONGS_EQUAL(writes, m.writes().size());  // refused without touching a mailbox
  UNSIGNED_LONGS_EQUAL(2, d->tx_queue_overflows());
  UNSIGNED_LONGS_EQUAL(2, d->stats().tx_dropped_full);
  UNSIGNED_LONGS_EQUAL(accepted, d->stats().tx_frames);
  UNSIGNED_LONGS_EQUAL(ModelDriver::kTxQueueSize, d->tx_queue_peak());
  std::vector<hal::CanFrame> wire;
  for (int i = 0; i < 50; ++i) {
    hal::CanFrame out;
    if (!m.transmit_one(out)) break;
    wire.push_back(out);
    service_irqs(m, *d);
  }
  UNSIGNED_LONGS_EQUAL(accepted, wire.size());
  for (std::uint32_t i = 0; i < accepted; ++i) UNSIGNED_LONGS_EQUAL(0x400 + i, wire[i].id);
  CHECK(d->send(frame(0x7FF, 8, 99)) == hal::CanStatus::Ok);
  STRCMP_EQUAL("", m.violations_text().c_str());
}

// A completion whose interrupt has not run yet (or was missed) does not let a
// new frame overtake the queued ones: send() moves them in first.
TEST(BxCan, queued_frames_go_before_a_new_one_even_before_the_interrupt) {
  open_ok();
  for (std::uint32_t i = 0; i < 5; ++i) {
    CHECK(d->send(frame(0x500 + i, 8, static_cast<std::uint8_t>(i))) == hal::CanStatus::Ok);
  }
  std::vector<hal::CanFrame> wire = m.transmit_pending();  // 0x500..0x502, no interrupt served
  UNSIGNED_LONGS_EQUAL(3, wire.size());
  CHECK(d->send(frame(0x505, 8, 5)) == hal::CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0, d->tx_queued());
  const std::vector<hal::CanFrame> more = m.transmit_pending();
  UNSIGNED_LONGS_EQUAL(3, more.size());
  UNSIGNED_LONGS_EQUAL(0x503, more[0].id);
  UNSIGNED_LONGS_EQUAL(0x504, more[1].id);
  UNSIGNED_LONGS_EQUAL(0x505, more[2].id);
  STRCMP_EQUAL("", m.violations_text().c_str());
}

namespace {
/// A broken Io policy whose lock does nothing: the model's lock rule must see it.
struct NoLockIo : ModelIo {
  std::uint32_t lock() const { return 0u; }
  void unlock(std::uint32_t) const {}
};
}  // namespace

TEST(BxCan, a_driver_that_writes_mailboxes_without_the_lock_is_caught) {
  bx::Driver<NoLockIo> broken{m.regs(), clock, betamu::test::board_config(), NoLockIo{{&m}}};
  CHECK(broken.open() == hal::CanStatus::Ok);
  CHECK(broken.send(frame(0x200, 8, 1)) == hal::CanStatus::Ok);
  CHECK(m.violations_text().find("outside the transmit lock") != std::string::npos);
}

TEST(BxCan, send_writes_the_identifier_word_with_txrq_last) {
  open_ok();
  const std::size_t before = m.writes().size();
  CHECK(d->send(frame(0x123, 8, 9)) == hal::CanStatus::Ok);
  std::vector<std::uint32_t> mb0;
  for (std::size_t i = before; i < m.writes().size(); ++i) {
    const std::uint32_t off = m.writes()[i].offset;
    if (off >= 0x180 && off < 0x190) mb0.push_back(off);
  }
  UNSIGNED_LONGS_EQUAL(4, mb0.size());
  UNSIGNED_LONGS_EQUAL(0x180, mb0.back());  // TIR last
}

TEST(BxCan, send_rejects_fd_and_bad_frames) {
  open_ok();
  hal::CanFrame fd = frame(0x100, 8, 1);
  fd.fd = true;
  CHECK(d->send(fd) == hal::CanStatus::Invalid);
  hal::CanFrame big = frame(0x100, 8, 1);
  big.len = 9;
  CHECK(d->send(big) == hal::CanStatus::Invalid);
  CHECK(d->send(frame(0x800, 1, 1)) == hal::CanStatus::Invalid);
  UNSIGNED_LONGS_EQUAL(0, d->stats().tx_frames);
}

TEST(BxCan, failed_transmissions_raise_tec_through_warning_passive_to_bus_off_and_abom_recovers) {
  open_ok();
  m.tx_errors(12, 3);  // TEC 96
  service_irqs(m, *d);
  CHECK(d->state() == hal::CanBusState::ErrorWarning);
  UNSIGNED_LONGS_EQUAL(96, d->error_counters().tx);
  m.tx_errors(4, 3);  // TEC 128
  service_irqs(m, *d);
  CHECK(d->state() == hal::CanBusState::ErrorPassive);
  m.rx_errors(5);
  UNSIGNED_LONGS_EQUAL(5, d->error_counters().rx);
  // A frame that keeps failing (automatic retransmission) takes TEC past 255.
  CHECK(d->send(frame(0x200, 8, 1)) == hal::CanStatus::Ok);
  for (int i = 0; i < 20; ++i) m.transmit_pending(false);
  service_irqs(m, *d);
  CHECK(d->state() == hal::CanBusState::BusOff);
  UNSIGNED_LONGS_EQUAL(256, d->error_counters().tx);
  CHECK(d->send(frame(0x200, 8, 1)) == hal::CanStatus::BusOff);
  UNSIGNED_LONGS_EQUAL(1, d->stats().bus_off_events);
  UNSIGNED_LONGS_EQUAL(1, d->stats().tx_dropped_other);
  CHECK(d->stats().error_frames >= 1u);
  // ABOM: back after 128 x 11 recessive bits, without software action.
  m.recessive_sequences(127);
  CHECK(d->state() == hal::CanBusState::BusOff);
  m.recessive_sequences(1);
  CHECK(d->state() == hal::CanBusState::ErrorActive);
  UNSIGNED_LONGS_EQUAL(1, d->bus_off_recoveries());
  UNSIGNED_LONGS_EQUAL(0, d->error_counters().tx);
  // The frame still pending in its mailbox goes out; the next one is accepted.
  const auto wire = m.transmit_pending();
  UNSIGNED_LONGS_EQUAL(1, wire.size());
  CHECK(d->send(frame(0x201, 8, 2)) == hal::CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(0, d->tx_errors());  // retransmitted until it succeeded: no RQCP with TERR
  CHECK(d->stats().state_changes >= 4u);
  STRCMP_EQUAL("", m.violations_text().c_str());
}

TEST(BxCan, sce_interrupt_clears_erri_and_rearms_lec) {
  open_ok();
  m.rx_errors(1, 2);  // stuff error
  CHECK(m.sce_irq());
  d->on_sce_irq();
  CHECK_FALSE(m.sce_irq());
  UNSIGNED_LONGS_EQUAL(7, (m.regs()->ESR & bx::kEsrLecMask) >> bx::kEsrLecShift);
  UNSIGNED_LONGS_EQUAL(1, d->stats().error_frames);
}

TEST(BxCan, close_returns_to_init_mode_and_reopen_works) {
  matrix_filters();
  open_ok();
  for (std::uint32_t i = 0; i < 5; ++i) CHECK(d->send(frame(0x200 + i, 8, 1)) == hal::CanStatus::Ok);
  UNSIGNED_LONGS_EQUAL(2, d->tx_queued());
  d->close();
  UNSIGNED_LONGS_EQUAL(0, d->tx_queued());  // queued frames dropped with the pending ones
  CHECK(m.mode() == BxCanModel::Mode::Init);
  CHECK(d->state() == hal::CanBusState::Stopped);
  UNSIGNED_LONGS_EQUAL(bx::kTsrTmeAll, m.read(0x008) & bx::kTsrTmeAll);  // pending request aborted
  hal::TimedCanFrame out;
  CHECK(d->receive(out) == hal::CanStatus::NotOpen);
  LONGS_EQUAL(-1, m.deliver(frame(proto::kIdImu, 8, 1)));
  open_ok();
  LONGS_EQUAL(0, m.deliver(frame(proto::kIdImu, 8, 1)));
  UNSIGNED_LONGS_EQUAL(0, d->stats().tx_frames);
}
