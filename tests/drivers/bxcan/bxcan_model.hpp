// A register-level model of the STM32F4 bxCAN (CAN1), written from RM0090
// (rev 19) chapter 32, for the driver's host tests. It owns a
// bxcan::Registers block; the driver reaches it through ModelIo, so every
// read and write goes through read()/write() here, which apply the register
// semantics the driver depends on:
//
// - operating modes (32.4): Sleep after reset (MCR.SLEEP, MSR.SLAK);
//   initialization only when INRQ = 1 and SLEEP = 0; normal when both are 0
//   and the bus was idle (11 recessive bits). MSR.INAK/SLAK follow a mode
//   request only after `ack_polls` reads of MSR (the hardware needs bus
//   clocks to synchronise), so a driver that does not wait for them sees the
//   old mode;
// - CAN_BTR is writable in initialization mode only (32.9.2: "can only be
//   accessed by software when the CAN hardware is in initialization mode");
//   otherwise the write is ignored and recorded as a violation;
// - filters (32.7.4): FM1R, FS1R, FFA1R are writable only with FMR.FINIT = 1;
//   a bank's FR1/FR2 only with FINIT = 1 or the bank inactive (FA1R);
//   no frame is received while FINIT = 1; acceptance by list or mask,
//   16- or 32-bit scale, bank order giving priority;
// - transmit mailboxes (32.7.1): a mailbox is written while empty (TME);
//   writes to a pending mailbox are ignored (violation); TXRQ in TIR makes it
//   pending with the contents it has at that moment; TSR.CODE names the
//   lowest empty mailbox; transmission order by identifier or, with TXFP, by
//   request order; completion sets RQCP/TXOK (or TERR); RQCP is rc_w1 and
//   clears TXOK/ALST/TERR with it; ABRQ aborts a pending request;
// - receive FIFOs (32.7.5): three messages each; FMP counts; the output
//   mailbox shows the oldest; RFOM releases it; a fourth message sets FOVR
//   (with RFLM = 0 it replaces the newest, with RFLM = 1 it is discarded);
//   FULL and FOVR are rc_w1;
// - errors (32.7.6): TEC/REC in ESR with EWGF (>= 96), EPVF (> 127), BOFF
//   (TEC > 255); in bus-off the node sends nothing; with ABOM it rejoins
//   after 128 occurrences of 11 recessive bits (counters cleared); without
//   ABOM only after software sets and clears INRQ and then the same wait;
//   LEC is writable by software; MSR.ERRI (rc_w1) is set on an enabled error
//   condition.
//
// Interrupt lines are reported by rx_irq(fifo) / sce_irq() / tx_irq() (IER &
// status) for the test to call the driver's handlers. With require_tx_lock,
// a transmit mailbox written while the driver does not hold its transmit lock
// (ModelIo::lock, the ECU's PRIMASK) is a violation: the task's send() and the
// transmit interrupt share the mailboxes.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "betamu/drivers/bxcan_regs.hpp"
#include "betamu/hal/can_frame.hpp"

namespace betamu::test {

namespace bx = betamu::drivers::bxcan;

class BxCanModel {
 public:
  BxCanModel() { reset(); }

  enum class Mode { Sleep, Init, Normal };

  /// Hardware reset: every register at its reset value (RM0090 32.9).
  void reset();

  // --- register access (ModelIo) ---------------------------------------------
  std::uint32_t read(std::uint32_t offset);
  void write(std::uint32_t offset, std::uint32_t value);
  bx::Registers* regs() { return &regs_; }
  std::uint32_t offset_of(const volatile std::uint32_t* reg) const {
    return static_cast<std::uint32_t>(reinterpret_cast<const volatile char*>(reg) -
                                      reinterpret_cast<const volatile char*>(&regs_));
  }

  // --- the bus side ------------------------------------------------------------
  /// A frame arrives from the bus. Returns the FIFO it went to (0/1), or -1
  /// when the controller is not in normal mode, is bus-off, in filter init,
  /// or no active filter accepts it.
  int deliver(const hal::CanFrame& f);
  /// Transmits the pending mailboxes (in the controller's priority order),
  /// all succeeding (ok) or all failing with a bit error (TEC + 8 each).
  /// Returns the frames that went on the bus.
  std::vector<hal::CanFrame> transmit_pending(bool ok = true);
  /// Transmits only the first pending mailbox in the controller's priority
  /// order (one frame's bus time), successfully. Returns false when none is
  /// pending (or the node cannot send); out is the frame that went on the bus.
  bool transmit_one(hal::CanFrame& out);
  /// n bus errors of this node as transmitter (TEC + 8 each) or receiver
  /// (REC + 1 each), LEC set to `lec`.
  void tx_errors(std::uint32_t n, std::uint32_t lec = 3);
  void rx_errors(std::uint32_t n, std::uint32_t lec = 1);
  /// n occurrences of 11 consecutive recessive bits (bus-off recovery).
  void recessive_sequences(std::uint32_t n);

  /// Interrupt lines.
  bool rx_irq(std::uint32_t fifo) const;
  bool sce_irq() const;
  /// CAN1_TX: TMEIE and a request completed (RQCP0..2).
  bool tx_irq() const;

  /// The driver's transmit lock (ModelIo::lock / unlock), nesting depth.
  std::uint32_t tx_lock_depth = 0;
  /// Mailbox writes outside the transmit lock are violations.
  bool require_tx_lock = false;

  // --- inspection ------------------------------------------------------------
  Mode mode() const { return mode_; }
  std::uint32_t fifo_level(std::uint32_t fifo) const {
    return static_cast<std::uint32_t>(fifo_[fifo & 1u].size());
  }
  bool filter_init() const { return (regs_.FMR & bx::kFmrFinit) != 0u; }
  const std::vector<std::string>& violations() const { return violations_; }
  std::string violations_text() const;
  /// Register writes in order (offset, value), for sequence checks.
  struct Access {
    std::uint32_t offset;
    std::uint32_t value;
    Mode mode;  ///< the mode the controller was in at the write
  };
  const std::vector<Access>& writes() const { return writes_; }
  std::uint32_t msr_reads() const { return msr_reads_; }
  std::uint32_t ack_polls = 2;  ///< MSR reads before INAK/SLAK follow a request
  bool bus_idle = true;         ///< 11 recessive bits are seen (normal mode can be entered)
  std::uint32_t tec() const { return tec_; }
  std::uint32_t rec() const { return rec_; }

 private:
  struct Pending {
    bool used = false;
    std::uint32_t order = 0;  ///< request order (TXFP)
  };
  struct RxMsg {
    std::uint32_t rir, rdtr, rdlr, rdhr;
  };
  void violation(const std::string& what) { violations_.push_back(what); }
  void update_mode_request();
  void settle_mode();
  void update_esr();
  void show_fifo(std::uint32_t fifo);
  bool bank_matches(std::uint32_t bank, std::uint32_t rir, std::uint32_t& fmi) const;

  bx::Registers regs_{};
  Mode mode_ = Mode::Sleep;
  Mode target_ = Mode::Sleep;
  std::uint32_t polls_left_ = 0;
  bool bus_off_ = false;
  bool abom_wait_inrq_ = false;  ///< bus-off without ABOM: software must toggle INRQ
  bool inrq_seen_in_bus_off_ = false;
  std::uint32_t recessive_ = 0;  ///< recessive sequences counted in bus-off
  std::uint32_t tec_ = 0;
  std::uint32_t rec_ = 0;
  std::uint32_t lec_ = 0;
  Pending pending_[3];
  std::uint32_t request_counter_ = 0;
  std::deque<RxMsg> fifo_[2];
  std::vector<std::string> violations_;
  std::vector<Access> writes_;
  std::uint32_t msr_reads_ = 0;
};

/// The driver's Io policy on the model.
struct ModelIo {
  BxCanModel* model = nullptr;
  std::uint32_t read(const volatile std::uint32_t& reg) const {
    return model->read(model->offset_of(&reg));
  }
  void write(volatile std::uint32_t& reg, std::uint32_t value) const {
    model->write(model->offset_of(&reg), value);
  }
  std::uint32_t lock() const { return model->tx_lock_depth++; }
  void unlock(std::uint32_t saved) const { model->tx_lock_depth = saved; }
};

}  // namespace betamu::test
