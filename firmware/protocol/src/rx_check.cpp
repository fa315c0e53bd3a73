// Receive checks: see ../include/betamu/protocol/rx_check.hpp and
// docs/can-protocol.md ("Protection on every frame").
#include "betamu/protocol/rx_check.hpp"

namespace betamu::protocol {

RxMsg rx_msg_of(std::uint32_t id) {
  return static_cast<RxMsg>(rx_index_of(kRxFrames, kRxMsgCount, id));
}

std::uint32_t rx_id_of(RxMsg msg) {
  const auto i = static_cast<std::uint32_t>(msg);
  return i < kRxMsgCount ? kRxFrames[i].id : 0u;
}

namespace detail {

RxVerdict check_frame(const RxFrameRow& row, RxCheckEntry& e, const hal::CanFrame& frame,
                      std::uint64_t rx_time_us) {
  if (frame.len != row.dlc) {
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
      // lost are round(gap / period) - 1 (halves rounded up). gap > 100 ms
      // makes the rounded count at least 10 at the matrix's 10 ms period.
      // Written as quotient and remainder so that no gap overflows.
      const std::uint64_t p = row.period_us > 0u ? row.period_us : 1u;
      const std::uint64_t periods = gap_us / p + ((gap_us % p) >= p - p / 2u ? 1u : 0u);
      add_saturating(e.lost_frames, periods > 0u ? periods - 1u : 0u);
      add_saturating(e.lost_gap, periods > 0u ? periods - 1u : 0u);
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

}  // namespace detail
}  // namespace betamu::protocol
