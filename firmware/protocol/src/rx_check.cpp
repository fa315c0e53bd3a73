// Receive checks: see ../include/betamu/protocol/rx_check.hpp and
// ../shared/spec/can-matrix.md ("Protection on every frame").
#include "betamu/protocol/rx_check.hpp"

#include "betamu/protocol/can_matrix.hpp"

namespace betamu::protocol {
namespace {

constexpr std::uint32_t kRxIds[kRxMsgCount] = {
    kIdImu,           kIdSteering,          kIdWheelSpeedFront, kIdWheelSpeedRear,
    kIdMotorCurrentFront, kIdMotorCurrentRear, kIdGroundSpeed,
};

constexpr std::uint32_t kU32Max = 0xFFFFFFFFu;
constexpr RxCheckEntry kNeverSeen{};

void add_saturating(std::uint32_t& counter, std::uint64_t n) {
  const std::uint64_t sum = static_cast<std::uint64_t>(counter) + n;
  counter = sum > kU32Max ? kU32Max : static_cast<std::uint32_t>(sum);
}

void inc(std::uint32_t& counter) { add_saturating(counter, 1u); }

// a - b, or 0 when b is later than a (a receive time that went backwards).
std::uint64_t elapsed(std::uint64_t a, std::uint64_t b) { return a > b ? a - b : 0u; }

void note_reject(RxCheckEntry& e, std::uint64_t t_us) {
  e.rejected_any = true;
  e.last_reject_us = t_us;
}

}  // namespace

RxMsg rx_msg_of(std::uint32_t id) {
  for (std::uint32_t i = 0; i < kRxMsgCount; ++i) {
    if (kRxIds[i] == id) return static_cast<RxMsg>(i);
  }
  return RxMsg::Count;
}

std::uint32_t rx_id_of(RxMsg msg) {
  const auto i = static_cast<std::uint32_t>(msg);
  return i < kRxMsgCount ? kRxIds[i] : 0u;
}

RxVerdict RxCheckTable::check(const hal::CanFrame& frame, std::uint64_t rx_time_us) {
  if (frame.extended || frame.remote || frame.fd) return RxVerdict::UnknownId;
  const RxMsg msg = rx_msg_of(frame.id);
  if (msg == RxMsg::Count) return RxVerdict::UnknownId;
  RxCheckEntry& e = entries_[static_cast<std::uint32_t>(msg)];

  if (frame.len != kDlc) {
    inc(e.dlc_failures);
    note_reject(e, rx_time_us);
    return RxVerdict::BadDlc;
  }
  if (frame_crc(frame.id, frame.data) != frame.data[7]) {
    inc(e.crc_failures);
    note_reject(e, rx_time_us);
    return RxVerdict::BadCrc;
  }
  const std::uint8_t counter = frame_counter(frame);
  if (e.seen && counter == e.last_counter) {
    inc(e.counter_failures);
    note_reject(e, rx_time_us);
    return RxVerdict::RepeatedCounter;
  }
  if (e.seen) {
    const std::uint64_t gap_us = elapsed(rx_time_us, e.last_accept_us);
    if (gap_us > kResyncAfterUs) {
      // Resynchronisation: the counter cannot measure the gap; the frames
      // lost are round(gap / 10 ms) - 1 (halves rounded up). gap > 100 ms
      // makes the rounded count at least 10.
      const std::uint64_t periods = (gap_us + kSendPeriodUs / 2u) / kSendPeriodUs;
      add_saturating(e.lost_frames, periods - 1u);
      add_saturating(e.lost_gap, periods - 1u);
    } else {
      const std::uint32_t step = static_cast<std::uint32_t>((counter - e.last_counter) & 0x0Fu);
      add_saturating(e.lost_frames, step - 1u);  // step is 1..15 (0 was rejected)
      add_saturating(e.lost_counter, step - 1u);
    }
  }
  e.seen = true;
  e.last_accept_us = rx_time_us;
  e.last_counter = counter;
  inc(e.accepted);
  return RxVerdict::Accepted;
}

const RxCheckEntry& RxCheckTable::entry(RxMsg msg) const {
  const auto i = static_cast<std::uint32_t>(msg);
  return i < kRxMsgCount ? entries_[i] : kNeverSeen;
}

// A last accepted frame later than now_us: the time base cannot be trusted for
// this input, which is stale and missing rather than fresh (a saturated
// elapsed time of 0 would keep it fresh for as long as the clock stays behind).
bool RxCheckTable::stale(RxMsg msg, std::uint64_t now_us) const {
  const RxCheckEntry& e = entry(msg);
  return !e.seen || now_us < e.last_accept_us || now_us - e.last_accept_us > kStaleAfterUs;
}

bool RxCheckTable::missing(RxMsg msg, std::uint64_t now_us) const {
  const RxCheckEntry& e = entry(msg);
  return !e.seen || now_us < e.last_accept_us || now_us - e.last_accept_us > kMissingAfterUs;
}

bool RxCheckTable::rejected_recently(RxMsg msg, std::uint64_t now_us) const {
  const RxCheckEntry& e = entry(msg);
  return e.rejected_any && elapsed(now_us, e.last_reject_us) <= kMissingAfterUs;
}

void RxCheckTable::reset() {
  for (RxCheckEntry& e : entries_) e = RxCheckEntry{};
}

}  // namespace betamu::protocol
