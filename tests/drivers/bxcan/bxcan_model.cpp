#include "bxcan_model.hpp"

#include <algorithm>
#include <cstdio>

namespace betamu::test {

namespace {

constexpr std::uint32_t kOffMcr = 0x000, kOffMsr = 0x004, kOffTsr = 0x008, kOffRf0r = 0x00C,
                        kOffRf1r = 0x010, kOffIer = 0x014, kOffEsr = 0x018, kOffBtr = 0x01C,
                        kOffTx = 0x180, kOffRx = 0x1B0, kOffFmr = 0x200, kOffFm1r = 0x204,
                        kOffFs1r = 0x20C, kOffFfa1r = 0x214, kOffFa1r = 0x21C, kOffFilter = 0x240;

std::string hex(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%03X", v);
  return b;
}

volatile std::uint32_t& word(bx::Registers& r, std::uint32_t offset) {
  return *reinterpret_cast<volatile std::uint32_t*>(reinterpret_cast<char*>(&r) + offset);
}

}  // namespace

void BxCanModel::reset() {
  regs_ = bx::Registers{};
  regs_.MCR = bx::kMcrResetValue;
  regs_.MSR = bx::kMsrResetValue;
  regs_.TSR = 0;  // TME/CODE computed on read
  regs_.BTR = bx::kBtrResetValue;
  regs_.FMR = bx::kFmrResetValue;
  mode_ = target_ = Mode::Sleep;
  polls_left_ = 0;
  bus_off_ = false;
  abom_wait_inrq_ = false;
  inrq_seen_in_bus_off_ = false;
  recessive_ = 0;
  tec_ = rec_ = lec_ = 0;
  for (auto& p : pending_) p = Pending{};
  request_counter_ = 0;
  fifo_[0].clear();
  fifo_[1].clear();
  update_esr();
}

std::string BxCanModel::violations_text() const {
  std::string s;
  for (const auto& v : violations_) s += v + "; ";
  return s;
}

void BxCanModel::update_mode_request() {
  const std::uint32_t mcr = regs_.MCR;
  const bool inrq = (mcr & bx::kMcrInrq) != 0u;
  const bool sleep = (mcr & bx::kMcrSleep) != 0u;
  Mode t = mode_;
  if (inrq && !sleep) t = Mode::Init;
  if (!inrq && sleep) t = Mode::Sleep;
  if (!inrq && !sleep) t = Mode::Normal;
  // INRQ and SLEEP both set: no transition (RM0090 figure 334).
  if (t != target_) {
    target_ = t;
    polls_left_ = ack_polls;
  }
  if (bus_off_ && inrq) inrq_seen_in_bus_off_ = true;
}

void BxCanModel::settle_mode() {
  if (target_ == mode_) return;
  if (polls_left_ > 0u) {
    --polls_left_;
    return;
  }
  if (target_ == Mode::Normal && !bus_idle) return;  // waits for 11 recessive bits
  mode_ = target_;
  std::uint32_t msr = regs_.MSR & ~(bx::kMsrInak | bx::kMsrSlak);
  if (mode_ == Mode::Init) msr |= bx::kMsrInak;
  if (mode_ == Mode::Sleep) msr |= bx::kMsrSlak;
  regs_.MSR = msr;
}

void BxCanModel::update_esr() {
  const std::uint32_t old = regs_.ESR;
  std::uint32_t esr = (std::min<std::uint32_t>(tec_, 255u) << bx::kEsrTecShift) |
                      (std::min<std::uint32_t>(rec_, 255u) << bx::kEsrRecShift) |
                      (lec_ << bx::kEsrLecShift);
  if (tec_ >= 96u || rec_ >= 96u) esr |= bx::kEsrEwgf;
  if (tec_ > 127u || rec_ > 127u) esr |= bx::kEsrEpvf;
  if (bus_off_) esr |= bx::kEsrBoff;
  regs_.ESR = esr;
  const std::uint32_t rose = esr & ~old;
  const std::uint32_t ier = regs_.IER;
  bool erri = false;
  if ((rose & bx::kEsrEwgf) != 0u && (ier & bx::kIerEwgie) != 0u) erri = true;
  if ((rose & bx::kEsrEpvf) != 0u && (ier & bx::kIerEpvie) != 0u) erri = true;
  if ((rose & bx::kEsrBoff) != 0u && (ier & bx::kIerBofie) != 0u) erri = true;
  const std::uint32_t lec_new = (esr & bx::kEsrLecMask) >> bx::kEsrLecShift;
  const std::uint32_t lec_old = (old & bx::kEsrLecMask) >> bx::kEsrLecShift;
  if (lec_new != lec_old && lec_new != 0u && lec_new != 7u && (ier & bx::kIerLecie) != 0u) {
    erri = true;
  }
  if (erri && (ier & bx::kIerErrie) != 0u) regs_.MSR |= bx::kMsrErri;
}

void BxCanModel::show_fifo(std::uint32_t f) {
  volatile std::uint32_t& rfr = f == 0u ? regs_.RF0R : regs_.RF1R;
  const auto n = static_cast<std::uint32_t>(fifo_[f].size());
  std::uint32_t v = (rfr & (bx::kRfFull | bx::kRfFovr)) | n;
  if (n < 3u) v &= ~bx::kRfFull;
  rfr = v;
  if (n > 0u) {
    const RxMsg& m = fifo_[f].front();
    regs_.rx[f].RIR = m.rir;
    regs_.rx[f].RDTR = m.rdtr;
    regs_.rx[f].RDLR = m.rdlr;
    regs_.rx[f].RDHR = m.rdhr;
  }
}

std::uint32_t BxCanModel::read(std::uint32_t offset) {
  if (offset == kOffMsr) {
    ++msr_reads_;
    settle_mode();
    return regs_.MSR;
  }
  if (offset == kOffTsr) {
    std::uint32_t tsr = regs_.TSR & ~(bx::kTsrTmeAll | (3u << bx::kTsrCodeShift));
    std::uint32_t code = 3u;
    for (std::uint32_t mb = 0; mb < 3u; ++mb) {
      if (!pending_[mb].used) {
        tsr |= bx::tsr_tme(mb);
        if (code == 3u) code = mb;
      }
    }
    if (code == 3u) code = 0u;  // all pending: CODE names the lowest-priority one (not modelled)
    return tsr | (code << bx::kTsrCodeShift);
  }
  if (offset >= kOffRx && offset < kOffRx + 32u) {
    const std::uint32_t f = (offset - kOffRx) / 16u;
    if (fifo_[f].empty()) violation("read of FIFO " + std::to_string(f) + " output mailbox while empty");
  }
  return word(regs_, offset);
}

void BxCanModel::write(std::uint32_t offset, std::uint32_t value) {
  writes_.push_back(Access{offset, value, mode_});
  if (offset == kOffMcr) {
    if ((value & bx::kMcrReset) != 0u) {
      reset();
      return;
    }
    regs_.MCR = value & 0x000100FFu;
    update_mode_request();
    return;
  }
  if (offset == kOffMsr) {
    regs_.MSR &= ~(value & (bx::kMsrErri | bx::kMsrWkui | bx::kMsrSlaki));
    return;
  }
  if (offset == kOffTsr) {
    std::uint32_t tsr = regs_.TSR;
    for (std::uint32_t mb = 0; mb < 3u; ++mb) {
      if ((value & bx::tsr_rqcp(mb)) != 0u) {
        tsr &= ~(bx::tsr_rqcp(mb) | bx::tsr_txok(mb) | bx::tsr_alst(mb) | bx::tsr_terr(mb));
      }
      if ((value & bx::tsr_abrq(mb)) != 0u && pending_[mb].used) {
        pending_[mb].used = false;
        regs_.tx[mb].TIR &= ~bx::kIrTxrq;
        tsr |= bx::tsr_rqcp(mb);
        tsr &= ~bx::tsr_txok(mb);
      }
    }
    regs_.TSR = tsr;
    return;
  }
  if (offset == kOffRf0r || offset == kOffRf1r) {
    const std::uint32_t f = offset == kOffRf0r ? 0u : 1u;
    volatile std::uint32_t& rfr = f == 0u ? regs_.RF0R : regs_.RF1R;
    rfr &= ~(value & (bx::kRfFull | bx::kRfFovr));
    if ((value & bx::kRfRfom) != 0u) {
      if (fifo_[f].empty()) {
        violation("RFOM on empty FIFO " + std::to_string(f));
      } else {
        fifo_[f].pop_front();
      }
    }
    show_fifo(f);
    return;
  }
  if (offset == kOffIer) {
    regs_.IER = value & 0x00038F7Fu;
    return;
  }
  if (offset == kOffEsr) {
    lec_ = (value & bx::kEsrLecMask) >> bx::kEsrLecShift;  // only LEC is writable
    const std::uint32_t keep_msr = regs_.MSR;
    update_esr();
    regs_.MSR = keep_msr;  // a software LEC write raises no interrupt
    return;
  }
  if (offset == kOffBtr) {
    if (mode_ != Mode::Init) {
      violation("BTR written outside initialization mode (" + hex(value) + ")");
      return;
    }
    regs_.BTR = value & 0xC37F03FFu;
    return;
  }
  if (offset >= kOffTx && offset < kOffTx + 48u) {
    const std::uint32_t mb = (offset - kOffTx) / 16u;
    const std::uint32_t reg = (offset - kOffTx) % 16u;
    if (pending_[mb].used) {
      violation("write to pending TX mailbox " + std::to_string(mb) + " at " + hex(offset));
      return;
    }
    if (require_tx_lock && tx_lock_depth == 0u) {
      violation("TX mailbox " + std::to_string(mb) + " written outside the transmit lock");
    }
    word(regs_, offset) = value;
    if (reg == 0u && (value & bx::kIrTxrq) != 0u) {
      pending_[mb] = Pending{true, request_counter_++};
      regs_.TSR &= ~(bx::tsr_rqcp(mb) | bx::tsr_txok(mb) | bx::tsr_alst(mb) | bx::tsr_terr(mb));
    }
    return;
  }
  if (offset >= kOffRx && offset < kOffRx + 32u) {
    violation("write to read-only RX mailbox register " + hex(offset));
    return;
  }
  if (offset == kOffFmr) {
    regs_.FMR = (bx::kFmrResetValue & ~0x3F01u) | (value & 0x3F01u);
    return;
  }
  if (offset == kOffFm1r || offset == kOffFs1r || offset == kOffFfa1r) {
    if (!filter_init()) {
      violation("filter configuration register " + hex(offset) + " written with FINIT = 0");
      return;
    }
    word(regs_, offset) = value & 0x0FFFFFFFu;
    return;
  }
  if (offset == kOffFa1r) {
    regs_.FA1R = value & 0x0FFFFFFFu;
    return;
  }
  if (offset >= kOffFilter && offset < kOffFilter + 8u * bx::kFilterBanks) {
    const std::uint32_t bank = (offset - kOffFilter) / 8u;
    if (!filter_init() && (regs_.FA1R & (1u << bank)) != 0u) {
      violation("filter bank " + std::to_string(bank) + " written while active and FINIT = 0");
      return;
    }
    word(regs_, offset) = value;
    return;
  }
  violation("write to reserved offset " + hex(offset));
}

bool BxCanModel::bank_matches(std::uint32_t bank, std::uint32_t rir, std::uint32_t& fmi) const {
  const std::uint32_t fr1 = regs_.filter[bank].FR1;
  const std::uint32_t fr2 = regs_.filter[bank].FR2;
  const bool list = (regs_.FM1R & (1u << bank)) != 0u;
  const bool scale32 = (regs_.FS1R & (1u << bank)) != 0u;
  const std::uint32_t v32 = rir & ~bx::kIrTxrq;
  // 16-bit form: STID[10:0] RTR IDE EXID[17:15].
  const std::uint32_t v16 = (((rir >> bx::kIrStidShift) & 0x7FFu) << 5) |
                            ((rir & bx::kIrRtr) != 0u ? bx::kFilter16Rtr : 0u) |
                            ((rir & bx::kIrIde) != 0u ? bx::kFilter16Ide : 0u) |
                            ((rir >> (bx::kIrExidShift + 15u)) & 7u);
  if (scale32 && list) {
    if (v32 == (fr1 & ~1u)) { fmi = 0; return true; }
    if (v32 == (fr2 & ~1u)) { fmi = 1; return true; }
    return false;
  }
  if (scale32) {
    fmi = 0;
    return ((v32 ^ fr1) & fr2 & ~1u) == 0u;
  }
  if (list) {
    const std::uint32_t ids[4] = {fr1 & 0xFFFFu, fr1 >> 16, fr2 & 0xFFFFu, fr2 >> 16};
    for (std::uint32_t i = 0; i < 4u; ++i) {
      if (v16 == ids[i]) { fmi = i; return true; }
    }
    return false;
  }
  // 16-bit mask: two id/mask pairs (FR1 = mask1:id1, FR2 = mask2:id2).
  if (((v16 ^ fr1) & (fr1 >> 16) & 0xFFFFu) == 0u) { fmi = 0; return true; }
  if (((v16 ^ fr2) & (fr2 >> 16) & 0xFFFFu) == 0u) { fmi = 1; return true; }
  return false;
}

int BxCanModel::deliver(const hal::CanFrame& f) {
  if (mode_ != Mode::Normal || bus_off_ || filter_init()) return -1;
  std::uint32_t rir = f.extended ? ((f.id & 0x1FFFFFFFu) << bx::kIrExidShift) | bx::kIrIde
                                 : (f.id & 0x7FFu) << bx::kIrStidShift;
  if (f.remote) rir |= bx::kIrRtr;
  // Priority (RM0090 32.7.4): 32-bit scale over 16-bit, list over mask,
  // then the lower filter number.
  const std::uint32_t can2sb = (regs_.FMR >> bx::kFmrCan2sbShift) & 0x3Fu;
  int best_bank = -1;
  int best_rank = 99;
  std::uint32_t best_fmi = 0;
  std::uint32_t number[2] = {0, 0};
  for (std::uint32_t b = 0; b < can2sb && b < bx::kFilterBanks; ++b) {
    const bool list = (regs_.FM1R & (1u << b)) != 0u;
    const bool scale32 = (regs_.FS1R & (1u << b)) != 0u;
    const std::uint32_t fifo = (regs_.FFA1R >> b) & 1u;
    const std::uint32_t filters = (scale32 ? 1u : 2u) * (list ? 2u : 1u);
    std::uint32_t sub = 0;
    if ((regs_.FA1R & (1u << b)) != 0u && bank_matches(b, rir, sub)) {
      const int rank = (scale32 ? 0 : 2) + (list ? 0 : 1);
      if (rank < best_rank) {
        best_rank = rank;
        best_bank = static_cast<int>(b);
        best_fmi = number[fifo] + sub;
      }
    }
    number[fifo] += filters;
  }
  if (best_bank < 0) return -1;
  const std::uint32_t fifo = (regs_.FFA1R >> best_bank) & 1u;
  RxMsg m{};
  m.rir = rir;
  m.rdtr = (f.len & 0xFu) | (best_fmi << bx::kDtFmiShift);
  for (std::uint32_t i = 0; i < 4u; ++i) {
    m.rdlr |= static_cast<std::uint32_t>(f.data[i]) << (8u * i);
    m.rdhr |= static_cast<std::uint32_t>(f.data[4u + i]) << (8u * i);
  }
  volatile std::uint32_t& rfr = fifo == 0u ? regs_.RF0R : regs_.RF1R;
  if (fifo_[fifo].size() >= 3u) {
    rfr |= bx::kRfFovr;
    if ((regs_.MCR & bx::kMcrRflm) == 0u) fifo_[fifo].back() = m;  // newest overwritten
  } else {
    fifo_[fifo].push_back(m);
    if (fifo_[fifo].size() == 3u) rfr |= bx::kRfFull;
  }
  if (rec_ > 0u) --rec_;
  update_esr();
  show_fifo(fifo);
  return static_cast<int>(fifo);
}

bool BxCanModel::transmit_one(hal::CanFrame& out) {
  if (mode_ != Mode::Normal || bus_off_) return false;
  int best = -1;
  const bool fifo_order = (regs_.MCR & bx::kMcrTxfp) != 0u;
  for (std::uint32_t mb = 0; mb < 3u; ++mb) {
    if (!pending_[mb].used) continue;
    if (best < 0) {
      best = static_cast<int>(mb);
      continue;
    }
    const auto b = static_cast<std::uint32_t>(best);
    const bool before = fifo_order ? pending_[mb].order < pending_[b].order
                                   : (regs_.tx[mb].TIR >> 1) < (regs_.tx[b].TIR >> 1);
    if (before) best = static_cast<int>(mb);
  }
  if (best < 0) return false;
  const auto mb = static_cast<std::uint32_t>(best);
  const bx::TxMailbox& m = regs_.tx[mb];
  const std::uint32_t tir = m.TIR;
  out = hal::CanFrame{};
  out.extended = (tir & bx::kIrIde) != 0u;
  out.id = out.extended ? tir >> bx::kIrExidShift : tir >> bx::kIrStidShift;
  out.remote = (tir & bx::kIrRtr) != 0u;
  out.len = static_cast<std::uint8_t>(m.TDTR & 0xFu);
  for (std::uint32_t i = 0; i < 4u; ++i) {
    out.data[i] = static_cast<std::uint8_t>(m.TDLR >> (8u * i));
    out.data[4u + i] = static_cast<std::uint8_t>(m.TDHR >> (8u * i));
  }
  pending_[mb].used = false;
  regs_.tx[mb].TIR &= ~bx::kIrTxrq;
  regs_.TSR |= bx::tsr_rqcp(mb) | bx::tsr_txok(mb);
  if (tec_ > 0u) --tec_;
  update_esr();
  return true;
}

std::vector<hal::CanFrame> BxCanModel::transmit_pending(bool ok) {
  std::vector<hal::CanFrame> out;
  if (mode_ != Mode::Normal || bus_off_) return out;
  std::vector<std::uint32_t> order;
  for (std::uint32_t mb = 0; mb < 3u; ++mb) {
    if (pending_[mb].used) order.push_back(mb);
  }
  const bool fifo_order = (regs_.MCR & bx::kMcrTxfp) != 0u;
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (fifo_order) return pending_[a].order < pending_[b].order;
    return (regs_.tx[a].TIR >> 1) < (regs_.tx[b].TIR >> 1);  // lower identifier wins
  });
  for (std::uint32_t mb : order) {
    if (bus_off_) break;
    const bx::TxMailbox& m = regs_.tx[mb];
    if (ok) {
      hal::CanFrame f;
      const std::uint32_t tir = m.TIR;
      f.extended = (tir & bx::kIrIde) != 0u;
      f.id = f.extended ? tir >> bx::kIrExidShift : tir >> bx::kIrStidShift;
      f.remote = (tir & bx::kIrRtr) != 0u;
      f.len = static_cast<std::uint8_t>(m.TDTR & 0xFu);
      for (std::uint32_t i = 0; i < 4u; ++i) {
        f.data[i] = static_cast<std::uint8_t>(m.TDLR >> (8u * i));
        f.data[4u + i] = static_cast<std::uint8_t>(m.TDHR >> (8u * i));
      }
      out.push_back(f);
      pending_[mb].used = false;
      regs_.tx[mb].TIR &= ~bx::kIrTxrq;
      regs_.TSR |= bx::tsr_rqcp(mb) | bx::tsr_txok(mb);
      if (tec_ > 0u) --tec_;
    } else {
      regs_.TSR |= bx::tsr_terr(mb);
      if ((regs_.MCR & bx::kMcrNart) != 0u) {
        pending_[mb].used = false;
        regs_.tx[mb].TIR &= ~bx::kIrTxrq;
        regs_.TSR |= bx::tsr_rqcp(mb);
      }
      tx_errors(1, 5);
    }
  }
  update_esr();
  return out;
}

void BxCanModel::tx_errors(std::uint32_t n, std::uint32_t lec) {
  for (std::uint32_t i = 0; i < n && !bus_off_; ++i) {
    tec_ += 8u;
    lec_ = lec & 7u;
    if (tec_ > 255u) {
      bus_off_ = true;
      inrq_seen_in_bus_off_ = false;
      recessive_ = 0;
    }
    update_esr();
  }
}

void BxCanModel::rx_errors(std::uint32_t n, std::uint32_t lec) {
  for (std::uint32_t i = 0; i < n; ++i) {
    if (rec_ < 255u) ++rec_;
    lec_ = lec & 7u;
    update_esr();
  }
}

void BxCanModel::recessive_sequences(std::uint32_t n) {
  if (!bus_off_) return;
  const bool abom = (regs_.MCR & bx::kMcrAbom) != 0u;
  // Without ABOM the recovery waits for software: INRQ set and cleared again.
  if (!abom && !(inrq_seen_in_bus_off_ && (regs_.MCR & bx::kMcrInrq) == 0u)) return;
  recessive_ += n;
  if (recessive_ >= 128u) {
    bus_off_ = false;
    tec_ = rec_ = 0;
    recessive_ = 0;
    update_esr();
  }
}

bool BxCanModel::rx_irq(std::uint32_t f) const {
  const std::uint32_t rfr = f == 0u ? regs_.RF0R : regs_.RF1R;
  const std::uint32_t ier = regs_.IER;
  const std::uint32_t fmpie = f == 0u ? bx::kIerFmpie0 : bx::kIerFmpie1;
  const std::uint32_t ffie = f == 0u ? bx::kIerFfie0 : bx::kIerFfie1;
  const std::uint32_t fovie = f == 0u ? bx::kIerFovie0 : bx::kIerFovie1;
  return ((ier & fmpie) != 0u && (rfr & bx::kRfFmpMask) != 0u) ||
         ((ier & ffie) != 0u && (rfr & bx::kRfFull) != 0u) ||
         ((ier & fovie) != 0u && (rfr & bx::kRfFovr) != 0u);
}

bool BxCanModel::tx_irq() const {
  const std::uint32_t rqcp = bx::tsr_rqcp(0) | bx::tsr_rqcp(1) | bx::tsr_rqcp(2);
  return (regs_.IER & bx::kIerTmeie) != 0u && (regs_.TSR & rqcp) != 0u;
}

bool BxCanModel::sce_irq() const {
  return (regs_.MSR & bx::kMsrErri) != 0u && (regs_.IER & bx::kIerErrie) != 0u;
}

}  // namespace betamu::test
