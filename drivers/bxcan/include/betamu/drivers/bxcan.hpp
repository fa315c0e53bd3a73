// bxCAN driver (STM32F4 CAN1) behind the HAL CAN interface (hal/can.hpp).
//
//   Config cfg;  cfg.timing = compute_bit_timing(board_apb1_hz, 500000u);
//   BxCan can(reinterpret_cast<bxcan::Registers*>(bxcan::kCan1Base), clock, cfg);
//   can.set_filters(...); can.open();
//   CAN1_RX0_IRQHandler: can.on_rx_irq(0);  CAN1_RX1_IRQHandler: can.on_rx_irq(1);
//   CAN1_SCE_IRQHandler: can.on_sce_irq();  CAN1_TX_IRQHandler: can.on_tx_irq();
//
// Register access goes through an Io policy on a struct of volatile registers
// at an injectable base address: MmioIo (plain volatile loads and stores) on
// the ECU; the host tests use a register-level model of the peripheral
// (tests/drivers/bxcan) with the same driver code.
//
// - Bit timing: Config::timing, the HAL's calculator over the bxCAN's limits
//   (bxcan_timing.hpp) from the board's APB1 clock (the image checks it at
//   compile time); CAN_BTR written in initialization mode only (INRQ/INAK
//   handshake, SLEEP left first). open() refuses a timing CAN_BTR cannot hold.
// - Acceptance filters: exact 11-bit identifiers four per bank (16-bit list
//   mode), other filters one per bank (32-bit mask mode), banks alternating
//   between FIFO 0 and FIFO 1; configured in filter init mode (FMR.FINIT) with
//   the banks deactivated. Inverted filters are Unsupported (no such mode).
// - Transmit: the three mailboxes, chronological order (MCR.TXFP), and behind
//   them a bounded software queue (kTxQueueSize frames, FIFO): a frame that
//   finds every mailbox pending (or frames already waiting) is queued, and the
//   transmit-complete interrupt (TMEIE, CAN1_TX) moves the queue's oldest
//   frames into the mailboxes as they free, so the frames reach the bus in
//   the order send() accepted them. A full queue refuses the frame at once
//   (TxFull, counted in tx_dropped_full and tx_queue_overflows()): send()
//   never waits. Completed requests (RQCP) are reaped by the interrupt and on
//   each send(); the mailbox writes and the queue are shared by the two and
//   guarded by Io::lock() (PRIMASK on the ECU, hal/cortexm/irq_lock.hpp, a
//   few dozen instructions).
// - Receive: on_rx_irq(fifo) empties that FIFO (at most its three messages)
//   into a lock-free SPSC ring (SpscRing, 64 frames) with the receive time;
//   receive() pops from the ring in task context. A full ring or a hardware
//   FIFO overrun (FOVR) is counted in rx_overruns.
// - Errors: ESR's TEC/REC and flags give error_counters() and state();
//   on_sce_irq() counts bus-off transitions and error frames (LEC).
//   Automatic bus-off management (MCR.ABOM): the controller rejoins the bus
//   by itself after 128 x 11 recessive bits; send() returns BusOff meanwhile.
//
// Threading: one task calls the CanBus methods; on_rx_irq / on_sce_irq /
// on_tx_irq run in interrupt context. Shared with the receive and error
// interrupts: the ring and counters (atomics / SPSC). Shared with the transmit
// interrupt: the mailboxes and the transmit queue, touched only inside
// Io::lock() / Io::unlock().
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>

#include "betamu/drivers/bxcan_regs.hpp"
#include "betamu/drivers/bxcan_timing.hpp"
#include "betamu/drivers/spsc_ring.hpp"
#include "betamu/hal/can.hpp"
#include "betamu/hal/clock.hpp"
#include "betamu/hal/cortexm/irq_lock.hpp"

namespace betamu::drivers::bxcan {

/// Register access on the real peripheral. lock() / unlock() guard the
/// transmit path that send() and on_tx_irq() share: PRIMASK on the Cortex-M
/// (hal/cortexm/irq_lock.hpp: every interrupt held off for the few dozen
/// instructions of a mailbox write or a queue step; the receive FIFOs hold
/// three frames, about 0.7 ms of bus time, so no frame waits long enough to be
/// lost); a no-op on the host, whose tests call the interrupt handler from the
/// same thread.
struct MmioIo {
  static std::uint32_t read(const volatile std::uint32_t& reg) { return reg; }
  static void write(volatile std::uint32_t& reg, std::uint32_t value) { reg = value; }
  static std::uint32_t lock() { return hal::cortexm::irq_save(); }
  static void unlock(std::uint32_t saved) { hal::cortexm::irq_restore(saved); }
};

struct Config {
  BitTiming timing{};  ///< from the board's clock (compute_bit_timing); open() refuses an invalid one
  std::uint32_t first_filter_bank = 0;              ///< CAN1: 0; CAN2: CAN2SB
  std::uint32_t filter_banks = kCan1FilterBanks;    ///< banks this controller may use
  std::uint32_t mode_timeout_polls = 100000;        ///< INAK polls before open() gives up
  bool loopback = false;                            ///< BTR.LBKM (self test)
  bool silent = false;                              ///< BTR.SILM (listen only)
};

/// One received frame as the interrupt stores it (24 bytes).
struct RxEntry {
  std::uint64_t time_us = 0;  ///< receive time (interrupt entry), us
  std::uint32_t id = 0;
  std::uint8_t len = 0;
  std::uint8_t flags = 0;     ///< bit 0 extended, bit 1 remote
  std::uint8_t data[8] = {};
};

/// One frame waiting for a transmit mailbox (16 bytes: classic CAN only, what
/// a mailbox holds; a hal::CanFrame has room for 64 FD bytes).
struct TxEntry {
  std::uint32_t id = 0;
  std::uint8_t len = 0;
  bool extended = false;
  bool remote = false;
  std::uint8_t data[8] = {};
};

/// A planned filter bank.
struct BankPlan {
  bool list16 = false;    ///< 16-bit list mode (4 ids); else 32-bit mask mode
  std::uint32_t fr1 = 0;
  std::uint32_t fr2 = 0;
};

template <class Io>
class Driver final : public hal::CanBus {
 public:
  static constexpr std::uint32_t kRxRingSize = 64;
  /// Software transmit queue behind the three mailboxes, frames. The control
  /// task publishes at most four frames a tick (three every period, the
  /// identity frame once a second): on a healthy bus the three mailboxes take
  /// the first three and one waits here. Eight hold two whole ticks' frames
  /// beyond the mailboxes; a bus that has not sent those within two periods
  /// is not keeping up, and older frames queued without bound would only
  /// delay the newer ones: the next frame is refused and counted instead.
  static constexpr std::uint32_t kTxQueueSize = 8;

  Driver(Registers* regs, const hal::Clock& clock, const Config& config = Config{}, Io io = Io{})
      : r_(regs), clock_(clock), cfg_(config), io_(io) {
    // Default: every data frame, standard or extended.
    banks_[0] = BankPlan{false, 0u, kIrRtr};
    n_banks_ = 1;
  }

  hal::CanStatus open() override;
  void close() override;
  hal::CanStatus set_filters(const hal::CanFilter* filters, std::size_t count) override;
  hal::CanStatus receive(hal::TimedCanFrame& out) override;
  hal::CanStatus send(const hal::CanFrame& frame) override;
  hal::CanBusState state() const override;
  hal::CanErrorCounters error_counters() const override;
  hal::CanStats stats() const override;

  /// CAN1_RX0 (fifo 0) / CAN1_RX1 (fifo 1) interrupt.
  void on_rx_irq(std::uint32_t fifo);
  /// CAN1_SCE interrupt: error and status change.
  void on_sce_irq();
  /// CAN1_TX interrupt (TMEIE: a mailbox request completed): reaps the
  /// completed mailboxes and moves queued frames into the free ones, oldest first.
  void on_tx_irq();

  /// Filter banks the current filter list occupies.
  std::uint32_t filter_banks_used() const { return n_banks_; }
  const BankPlan& bank_plan(std::uint32_t i) const { return banks_[i < kFilterBanks ? i : 0u]; }
  /// Transmissions the controller reported failed (TERR), since open().
  std::uint32_t tx_errors() const { return tx_errors_.load(std::memory_order_relaxed); }
  /// Frames waiting in the software transmit queue now.
  std::uint32_t tx_queued() const;
  /// The most frames that waited in the queue at once, since open().
  std::uint32_t tx_queue_peak() const { return tx_queue_peak_; }
  /// Frames refused because the queue was full (also in tx_dropped_full), since open().
  std::uint32_t tx_queue_overflows() const { return tx_queue_overflows_; }
  /// Times the controller left bus-off by itself (ABOM), since open().
  std::uint32_t bus_off_recoveries() const { return recoveries_.load(std::memory_order_relaxed); }
  bool is_open() const { return open_; }

 private:
  std::uint32_t rd(const volatile std::uint32_t& reg) const { return io_.read(reg); }
  void wr(volatile std::uint32_t& reg, std::uint32_t v) const { io_.write(reg, v); }
  bool wait_msr(std::uint32_t mask, std::uint32_t want) const;
  void apply_filters();
  void reap_tx();
  enum class MailboxWrite : std::uint8_t { Written, Full, Bad };
  MailboxWrite write_mailbox(const TxEntry& frame);
  void drain_tx_queue();
  hal::CanBusState track_state(std::uint32_t esr) const;

  Registers* r_;
  const hal::Clock& clock_;
  Config cfg_;
  Io io_;
  bool open_ = false;

  BankPlan banks_[kFilterBanks] = {};
  std::uint32_t n_banks_ = 0;

  SpscRing<RxEntry, kRxRingSize> ring_;
  // Written by the interrupts (and, for the state tracking, the task).
  std::atomic<std::uint32_t> rx_overruns_{0u};
  mutable std::atomic<std::uint32_t> bus_off_events_{0u};
  mutable std::atomic<std::uint32_t> state_changes_{0u};
  mutable std::atomic<std::uint32_t> recoveries_{0u};
  std::atomic<std::uint32_t> error_frames_{0u};
  mutable std::atomic<std::uint8_t> last_state_{static_cast<std::uint8_t>(hal::CanBusState::Stopped)};
  // Transmit path: the task (send) and the transmit interrupt, inside Io::lock().
  TxEntry tx_queue_[kTxQueueSize] = {};
  std::uint32_t tx_head_ = 0;   ///< index of the oldest queued frame
  std::uint32_t tx_count_ = 0;  ///< frames queued
  std::atomic<std::uint32_t> tx_errors_{0u};
  // Task only.
  std::uint32_t rx_frames_ = 0;
  std::uint32_t tx_frames_ = 0;
  std::uint32_t tx_dropped_full_ = 0;
  std::uint32_t tx_dropped_other_ = 0;
  std::uint32_t tx_queue_peak_ = 0;
  std::uint32_t tx_queue_overflows_ = 0;
};

/// The ECU's driver.
using BxCan = Driver<MmioIo>;

// --- implementation -----------------------------------------------------------

template <class Io>
bool Driver<Io>::wait_msr(std::uint32_t mask, std::uint32_t want) const {
  for (std::uint32_t i = 0; i < cfg_.mode_timeout_polls; ++i) {
    if ((rd(r_->MSR) & mask) == want) return true;
  }
  return false;
}

template <class Io>
hal::CanStatus Driver<Io>::open() {
  if (!timing_valid(cfg_.timing)) return hal::CanStatus::Invalid;
  if (cfg_.first_filter_bank + cfg_.filter_banks > kFilterBanks || cfg_.filter_banks == 0u) {
    return hal::CanStatus::Invalid;
  }
  open_ = false;
  // 1. Leave sleep mode and request initialization mode (RM0090 32.4.1):
  //    INAK = 1 and SLAK = 0 confirm it.
  wr(r_->MCR, (rd(r_->MCR) & ~kMcrSleep) | kMcrInrq);
  if (!wait_msr(kMsrInak | kMsrSlak, kMsrInak)) return hal::CanStatus::IoError;
  // 2. Operating options: automatic bus-off management, transmit in request
  //    order, automatic retransmission, FIFO overwrite on overrun, frozen in debug.
  wr(r_->MCR, kMcrInrq | kMcrAbom | kMcrTxfp | kMcrDbf);
  // 3. Bit timing (writable in initialization mode only).
  std::uint32_t btr = bxcan::btr(cfg_.timing);
  if (cfg_.loopback) btr |= kBtrLbkm;
  if (cfg_.silent) btr |= kBtrSilm;
  wr(r_->BTR, btr);
  // 4. Acceptance filters (filter init mode).
  apply_filters();
  // 5. Clear stale status, reset the counters and the ring (no interrupt yet).
  ring_.clear();
  rx_overruns_.store(0u, std::memory_order_relaxed);
  bus_off_events_.store(0u, std::memory_order_relaxed);
  state_changes_.store(0u, std::memory_order_relaxed);
  recoveries_.store(0u, std::memory_order_relaxed);
  error_frames_.store(0u, std::memory_order_relaxed);
  rx_frames_ = tx_frames_ = tx_dropped_full_ = tx_dropped_other_ = 0u;
  tx_errors_.store(0u, std::memory_order_relaxed);
  tx_head_ = tx_count_ = tx_queue_peak_ = tx_queue_overflows_ = 0u;
  wr(r_->TSR, tsr_rqcp(0) | tsr_rqcp(1) | tsr_rqcp(2));
  wr(r_->RF0R, kRfFull | kRfFovr);
  wr(r_->RF1R, kRfFull | kRfFovr);
  wr(r_->MSR, kMsrErri | kMsrWkui | kMsrSlaki);
  // 6. Interrupts: message pending and overrun on both FIFOs, error changes,
  //    transmit mailbox empty (a request completed: the queue moves on).
  wr(r_->IER, kIerTmeie | kIerFmpie0 | kIerFovie0 | kIerFmpie1 | kIerFovie1 | kIerEwgie |
                  kIerEpvie | kIerBofie | kIerLecie | kIerErrie);
  // 7. Normal mode: clear INRQ; INAK drops once 11 recessive bits were seen.
  wr(r_->MCR, rd(r_->MCR) & ~kMcrInrq);
  if (!wait_msr(kMsrInak, 0u)) {
    wr(r_->IER, 0u);
    return hal::CanStatus::IoError;
  }
  open_ = true;
  last_state_.store(static_cast<std::uint8_t>(hal::CanBusState::ErrorActive),
                    std::memory_order_relaxed);
  track_state(rd(r_->ESR));
  return hal::CanStatus::Ok;
}

template <class Io>
void Driver<Io>::close() {
  wr(r_->IER, 0u);
  {
    const std::uint32_t saved = io_.lock();
    tx_head_ = tx_count_ = 0u;  // queued frames are dropped with the pending ones
    io_.unlock(saved);
  }
  // Back to initialization mode (off the bus; pending transmissions aborted
  // first so the mailboxes are empty on the next open()).
  wr(r_->TSR, tsr_abrq(0) | tsr_abrq(1) | tsr_abrq(2));
  wr(r_->MCR, rd(r_->MCR) | kMcrInrq);
  (void)wait_msr(kMsrInak, kMsrInak);
  open_ = false;
  last_state_.store(static_cast<std::uint8_t>(hal::CanBusState::Stopped), std::memory_order_relaxed);
}

template <class Io>
hal::CanStatus Driver<Io>::set_filters(const hal::CanFilter* filters, std::size_t count) {
  if (count > hal::kCanMaxFilters || (filters == nullptr && count > 0u)) {
    return hal::CanStatus::Invalid;
  }
  BankPlan plan[kFilterBanks] = {};
  std::uint32_t n = 0;
  std::uint32_t slots = 0;  // used 16-bit slots of the open list bank
  std::uint32_t list_bank = 0;
  // Exact standard identifiers first, four per 16-bit list bank.
  for (std::size_t i = 0; i < count; ++i) {
    const hal::CanFilter& f = filters[i];
    if (f.invert) return hal::CanStatus::Unsupported;
    if (f.extended ? f.id > 0x1FFFFFFFu : f.id > 0x7FFu) return hal::CanStatus::Invalid;
    if (f.extended || (f.mask & 0x7FFu) != 0x7FFu) continue;
    const std::uint32_t v = filter16_std(f.id);
    if (slots == 0u) {
      if (n >= cfg_.filter_banks) return hal::CanStatus::Invalid;
      list_bank = n++;
      // Unused slots repeat the first id.
      plan[list_bank] = BankPlan{true, v | (v << 16), v | (v << 16)};
    }
    if (slots == 1u) plan[list_bank].fr1 = (plan[list_bank].fr1 & 0xFFFFu) | (v << 16);
    if (slots == 2u) plan[list_bank].fr2 = (plan[list_bank].fr2 & 0xFFFF0000u) | v;
    if (slots == 3u) plan[list_bank].fr2 = (plan[list_bank].fr2 & 0xFFFFu) | (v << 16);
    slots = (slots + 1u) & 3u;
  }
  // Masked or extended filters, one 32-bit mask bank each; IDE and RTR are
  // always compared (data frames of the filter's format only).
  for (std::size_t i = 0; i < count; ++i) {
    const hal::CanFilter& f = filters[i];
    if (!f.extended && (f.mask & 0x7FFu) == 0x7FFu) continue;
    if (n >= cfg_.filter_banks) return hal::CanStatus::Invalid;
    const std::uint32_t id = f.extended ? filter32_ext(f.id) : filter32_std(f.id);
    const std::uint32_t mask =
        (f.extended ? ((f.mask & 0x1FFFFFFFu) << kIrExidShift) : filter32_std(f.mask)) | kIrIde |
        kIrRtr;
    plan[n++] = BankPlan{false, id & mask, mask};
  }
  for (std::uint32_t b = 0; b < kFilterBanks; ++b) banks_[b] = plan[b];
  n_banks_ = n;
  if (open_) apply_filters();
  return hal::CanStatus::Ok;
}

template <class Io>
void Driver<Io>::apply_filters() {
  const std::uint32_t first = cfg_.first_filter_bank;
  std::uint32_t ours = 0;
  for (std::uint32_t b = 0; b < cfg_.filter_banks; ++b) ours |= 1u << (first + b);
  std::uint32_t used = 0;
  for (std::uint32_t b = 0; b < n_banks_; ++b) used |= 1u << (first + b);
  std::uint32_t list = 0;
  std::uint32_t fifo1 = 0;
  for (std::uint32_t b = 0; b < n_banks_; ++b) {
    if (banks_[b].list16) list |= 1u << (first + b);
    if ((b & 1u) != 0u) fifo1 |= 1u << (first + b);
  }
  // Filter init mode; deactivate our banks before changing them.
  wr(r_->FMR, rd(r_->FMR) | kFmrFinit);
  wr(r_->FA1R, rd(r_->FA1R) & ~ours);
  wr(r_->FM1R, (rd(r_->FM1R) & ~ours) | list);
  wr(r_->FS1R, (rd(r_->FS1R) & ~ours) | (ours & ~list));  // 32-bit scale unless 16-bit list
  wr(r_->FFA1R, (rd(r_->FFA1R) & ~ours) | fifo1);
  for (std::uint32_t b = 0; b < n_banks_; ++b) {
    wr(r_->filter[first + b].FR1, banks_[b].fr1);
    wr(r_->filter[first + b].FR2, banks_[b].fr2);
  }
  wr(r_->FA1R, rd(r_->FA1R) | used);
  wr(r_->FMR, rd(r_->FMR) & ~kFmrFinit);
}

template <class Io>
void Driver<Io>::on_rx_irq(std::uint32_t fifo) {
  const std::uint32_t f = fifo & 1u;
  volatile std::uint32_t& rfr = f == 0u ? r_->RF0R : r_->RF1R;
  const std::uint32_t status = rd(rfr);
  if ((status & kRfFovr) != 0u) {  // a message was lost in the hardware FIFO
    rx_overruns_.fetch_add(1u, std::memory_order_relaxed);
    wr(rfr, kRfFovr);
  }
  if ((status & kRfFull) != 0u) wr(rfr, kRfFull);
  const std::uint64_t now = clock_.now_us();
  // At most the FIFO's three messages: a message arriving meanwhile keeps
  // FMP non-zero and the interrupt pending.
  for (std::uint32_t i = 0; i < 3u && (rd(rfr) & kRfFmpMask) != 0u; ++i) {
    const RxMailbox& mb = r_->rx[f];
    const std::uint32_t rir = rd(mb.RIR);
    const std::uint32_t rdtr = rd(mb.RDTR);
    const std::uint32_t lo = rd(mb.RDLR);
    const std::uint32_t hi = rd(mb.RDHR);
    wr(rfr, kRfRfom);  // release the output mailbox
    RxEntry e;
    e.time_us = now;
    const bool ext = (rir & kIrIde) != 0u;
    e.id = ext ? (rir >> kIrExidShift) & 0x1FFFFFFFu : (rir >> kIrStidShift) & 0x7FFu;
    e.flags = static_cast<std::uint8_t>((ext ? 1u : 0u) | ((rir & kIrRtr) != 0u ? 2u : 0u));
    const std::uint32_t dlc = rdtr & kDtDlcMask;
    e.len = static_cast<std::uint8_t>(dlc > 8u ? 8u : dlc);
    for (std::uint32_t b = 0; b < 4u; ++b) {
      e.data[b] = static_cast<std::uint8_t>(lo >> (8u * b));
      e.data[4u + b] = static_cast<std::uint8_t>(hi >> (8u * b));
    }
    if (!ring_.push(e)) rx_overruns_.fetch_add(1u, std::memory_order_relaxed);
  }
}

template <class Io>
void Driver<Io>::on_sce_irq() {
  const std::uint32_t esr = rd(r_->ESR);
  const std::uint32_t lec = (esr & kEsrLecMask) >> kEsrLecShift;
  if (lec != 0u && lec != 7u) {
    error_frames_.fetch_add(1u, std::memory_order_relaxed);
    wr(r_->ESR, kEsrLecMask);  // LEC = 7 (software), so the next error shows
  }
  track_state(esr);
  wr(r_->MSR, kMsrErri);
}

template <class Io>
hal::CanBusState Driver<Io>::track_state(std::uint32_t esr) const {
  hal::CanBusState s = hal::CanBusState::ErrorActive;
  if ((esr & kEsrBoff) != 0u) {
    s = hal::CanBusState::BusOff;
  } else if ((esr & kEsrEpvf) != 0u) {
    s = hal::CanBusState::ErrorPassive;
  } else if ((esr & kEsrEwgf) != 0u) {
    s = hal::CanBusState::ErrorWarning;
  }
  const auto prev = static_cast<hal::CanBusState>(
      last_state_.exchange(static_cast<std::uint8_t>(s), std::memory_order_relaxed));
  if (prev != s && prev != hal::CanBusState::Stopped) {
    state_changes_.fetch_add(1u, std::memory_order_relaxed);
    if (s == hal::CanBusState::BusOff) bus_off_events_.fetch_add(1u, std::memory_order_relaxed);
    if (prev == hal::CanBusState::BusOff) recoveries_.fetch_add(1u, std::memory_order_relaxed);
  }
  return s;
}

template <class Io>
void Driver<Io>::reap_tx() {
  const std::uint32_t tsr = rd(r_->TSR);
  std::uint32_t clear = 0;
  for (std::uint32_t mb = 0; mb < 3u; ++mb) {
    if ((tsr & tsr_rqcp(mb)) == 0u) continue;
    if ((tsr & tsr_txok(mb)) == 0u) tx_errors_.fetch_add(1u, std::memory_order_relaxed);
    clear |= tsr_rqcp(mb);
  }
  if (clear != 0u) wr(r_->TSR, clear);
}

template <class Io>
typename Driver<Io>::MailboxWrite Driver<Io>::write_mailbox(const TxEntry& frame) {
  const std::uint32_t tsr = rd(r_->TSR);
  if ((tsr & kTsrTmeAll) == 0u) return MailboxWrite::Full;
  const std::uint32_t mb = (tsr >> kTsrCodeShift) & 3u;
  if (mb > 2u) return MailboxWrite::Bad;  // CODE points at no mailbox: the controller misbehaves
  TxMailbox& m = r_->tx[mb];
  std::uint32_t lo = 0;
  std::uint32_t hi = 0;
  const std::uint32_t len = frame.remote ? 0u : frame.len;
  for (std::uint32_t b = 0; b < 4u; ++b) {
    if (b < len) lo |= static_cast<std::uint32_t>(frame.data[b]) << (8u * b);
    if (4u + b < len) hi |= static_cast<std::uint32_t>(frame.data[4u + b]) << (8u * b);
  }
  // Data first, then the identifier word with TXRQ: the request takes the
  // mailbox's contents as they are at that moment.
  wr(m.TDTR, frame.len & kDtDlcMask);
  wr(m.TDLR, lo);
  wr(m.TDHR, hi);
  const std::uint32_t idw = frame.extended ? filter32_ext(frame.id) : filter32_std(frame.id);
  wr(m.TIR, idw | (frame.remote ? kIrRtr : 0u) | kIrTxrq);
  return MailboxWrite::Written;
}

template <class Io>
void Driver<Io>::drain_tx_queue() {
  // Oldest first, while a mailbox is free; at most the queue's length.
  for (std::uint32_t i = 0; i < kTxQueueSize && tx_count_ > 0u; ++i) {
    if (write_mailbox(tx_queue_[tx_head_]) != MailboxWrite::Written) return;
    tx_head_ = (tx_head_ + 1u) % kTxQueueSize;
    --tx_count_;
  }
}

template <class Io>
void Driver<Io>::on_tx_irq() {
  const std::uint32_t saved = io_.lock();
  reap_tx();  // clears RQCP: the interrupt line drops
  drain_tx_queue();
  io_.unlock(saved);
}

template <class Io>
std::uint32_t Driver<Io>::tx_queued() const {
  const std::uint32_t saved = io_.lock();
  const std::uint32_t n = tx_count_;
  io_.unlock(saved);
  return n;
}

template <class Io>
hal::CanStatus Driver<Io>::send(const hal::CanFrame& frame) {
  if (!open_) return hal::CanStatus::NotOpen;
  if (frame.fd || hal::validate_frame(frame) != hal::CanStatus::Ok) return hal::CanStatus::Invalid;
  TxEntry e;
  e.id = frame.id;
  e.len = frame.len;
  e.extended = frame.extended;
  e.remote = frame.remote;
  for (std::uint32_t b = 0; b < 8u; ++b) e.data[b] = frame.data[b];
  const std::uint32_t saved = io_.lock();
  reap_tx();
  if (track_state(rd(r_->ESR)) == hal::CanBusState::BusOff) {
    io_.unlock(saved);
    ++tx_dropped_other_;
    return hal::CanStatus::BusOff;
  }
  // Frames already waiting go first (request order), then this one: into a
  // mailbox when one is free and nothing waits, else at the queue's end.
  drain_tx_queue();
  if (tx_count_ == 0u) {
    const MailboxWrite w = write_mailbox(e);
    if (w == MailboxWrite::Written) {
      io_.unlock(saved);
      ++tx_frames_;
      return hal::CanStatus::Ok;
    }
    if (w == MailboxWrite::Bad) {
      io_.unlock(saved);
      ++tx_dropped_other_;
      return hal::CanStatus::IoError;
    }
  }
  if (tx_count_ >= kTxQueueSize) {
    io_.unlock(saved);
    ++tx_dropped_full_;
    ++tx_queue_overflows_;
    return hal::CanStatus::TxFull;
  }
  tx_queue_[(tx_head_ + tx_count_) % kTxQueueSize] = e;
  ++tx_count_;
  const std::uint32_t depth = tx_count_;
  io_.unlock(saved);
  if (depth > tx_queue_peak_) tx_queue_peak_ = depth;
  ++tx_frames_;
  return hal::CanStatus::Ok;
}

template <class Io>
hal::CanStatus Driver<Io>::receive(hal::TimedCanFrame& out) {
  if (!open_) return hal::CanStatus::NotOpen;
  RxEntry e;
  if (!ring_.pop(e)) return hal::CanStatus::NoFrame;
  out.time_us = e.time_us;
  out.frame = hal::CanFrame{};
  out.frame.id = e.id;
  out.frame.len = e.len;
  out.frame.extended = (e.flags & 1u) != 0u;
  out.frame.remote = (e.flags & 2u) != 0u;
  for (std::uint32_t b = 0; b < 8u; ++b) out.frame.data[b] = e.data[b];
  ++rx_frames_;
  return hal::CanStatus::Ok;
}

template <class Io>
hal::CanBusState Driver<Io>::state() const {
  if (!open_) return hal::CanBusState::Stopped;
  return track_state(rd(r_->ESR));
}

template <class Io>
hal::CanErrorCounters Driver<Io>::error_counters() const {
  const std::uint32_t esr = rd(r_->ESR);
  hal::CanErrorCounters c;
  c.tx = static_cast<std::uint16_t>((esr >> kEsrTecShift) & 0xFFu);
  c.rx = static_cast<std::uint16_t>((esr >> kEsrRecShift) & 0xFFu);
  if ((esr & kEsrBoff) != 0u) c.tx = 256u;  // bus-off: TEC passed 255
  return c;
}

template <class Io>
hal::CanStats Driver<Io>::stats() const {
  hal::CanStats s;
  s.rx_frames = rx_frames_;
  s.rx_overruns = rx_overruns_.load(std::memory_order_relaxed);
  s.tx_frames = tx_frames_;
  s.tx_dropped_full = tx_dropped_full_;
  s.tx_dropped_other = tx_dropped_other_;
  s.error_frames = error_frames_.load(std::memory_order_relaxed);
  s.bus_off_events = bus_off_events_.load(std::memory_order_relaxed);
  s.state_changes = state_changes_.load(std::memory_order_relaxed);
  return s;
}

extern template class Driver<MmioIo>;

}  // namespace betamu::drivers::bxcan
