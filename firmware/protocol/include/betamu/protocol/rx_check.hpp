// Receive checks in front of the control task: one entry per row of an input
// frame table (frame_table.hpp; kRxFrames for the CAN matrix: seen, last
// accepted time, last counter, failure counts), deciding accept or reject as
// docs/can-protocol.md ("Receive checks") says:
//
// - reject when len != the row's length, 8 (BadDlc), CRC mismatch (BadCrc), or
//   the counter equals the previous accepted counter of that id
//   (RepeatedCounter, always);
// - a counter step of more than 1 is accepted, the frames in between are lost;
// - when the previous accepted frame is older than 100 ms, the next good frame
//   is accepted whatever its counter step (resynchronisation) and the frames
//   lost are round(gap / the row's period, 10 ms) - 1 (a gap of exactly 100 ms still uses the
//   counter);
// - an unknown id, or an extended, remote or FD frame, changes no entry.
// Counts saturate at 2^32 - 1.
// Allocation-free; usable on the ECU.
#pragma once

#include <cstddef>
#include <cstdint>

#include "betamu/hal/can_frame.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/frame_table.hpp"

namespace betamu::protocol {

enum class RxVerdict : std::uint8_t {
  Accepted = 0,
  UnknownId,        ///< not an input frame of the table (also extended, remote or FD frames)
  BadDlc,           ///< len != the row's length
  BadCrc,           ///< CRC mismatch
  RepeatedCounter,  ///< counter equals the last accepted one (stuck sender)
};

/// Counter resynchronisation gap, us: after a longer gap the counter cannot
/// tell how many frames were lost (16 counter values are 160 ms at 10 ms).
inline constexpr std::uint64_t kResyncAfterUs = 100000;

struct RxCheckEntry {
  bool seen = false;                ///< a frame has been accepted
  std::uint64_t last_accept_us = 0; ///< receive time of the last accepted frame, us
  std::uint8_t last_counter = 0;    ///< counter of the last accepted frame
  std::uint32_t accepted = 0;       ///< frames accepted
  std::uint32_t crc_failures = 0;
  std::uint32_t counter_failures = 0;  ///< repeated counters
  std::uint32_t dlc_failures = 0;
  std::uint32_t lost_frames = 0;    ///< frames inferred lost: lost_counter + lost_gap (saturating)
  std::uint32_t lost_counter = 0;   ///< of these, counted from counter jumps (gap <= 100 ms)
  std::uint32_t lost_gap = 0;       ///< of these, estimated from gaps > 100 ms (round(gap/10 ms) - 1)
  bool rejected_any = false;        ///< a frame has been rejected at least once
  std::uint64_t last_reject_us = 0; ///< receive time of the last rejected frame, us
};

/// Index of an input frame id, or RxMsg::Count when id is not an input frame.
RxMsg rx_msg_of(std::uint32_t id);
/// The identifier of an input frame (0 for RxMsg::Count or beyond).
std::uint32_t rx_id_of(RxMsg msg);

namespace detail {
inline constexpr std::uint32_t kU32Max = 0xFFFFFFFFu;
inline constexpr RxCheckEntry kNeverSeen{};

inline void add_saturating(std::uint32_t& counter, std::uint64_t n) {
  const std::uint64_t sum = static_cast<std::uint64_t>(counter) + n;
  counter = sum > kU32Max ? kU32Max : static_cast<std::uint32_t>(sum);
}
inline void inc(std::uint32_t& counter) { add_saturating(counter, 1u); }
// a - b, or 0 when b is later than a (a receive time that went backwards).
inline std::uint64_t elapsed(std::uint64_t a, std::uint64_t b) { return a > b ? a - b : 0u; }
inline void note_reject(RxCheckEntry& e, std::uint64_t t_us) {
  e.rejected_any = true;
  e.last_reject_us = t_us;
}
/// The check of one frame against its row and entry (see the file comment).
RxVerdict check_frame(const RxFrameRow& row, RxCheckEntry& e, const hal::CanFrame& frame,
                      std::uint64_t rx_time_us);
}  // namespace detail

/// The receive checks over the N rows of an input frame table; entries are
/// indexed like the rows (an index >= N is a never-seen entry).
template <std::size_t N>
class RxChecks {
 public:
  explicit constexpr RxChecks(const RxFrameRow (&rows)[N]) : rows_(rows) {}

  static constexpr std::uint32_t size() { return static_cast<std::uint32_t>(N); }
  const RxFrameRow& row(std::uint32_t i) const { return rows_[i < N ? i : 0u]; }
  /// Index of a row's identifier, or N.
  std::uint32_t index_of(std::uint32_t id) const { return rx_index_of(rows_, size(), id); }

  /// Checks one received frame at its receive time rx_time_us and updates the
  /// entry. Unknown identifiers change no entry.
  RxVerdict check(const hal::CanFrame& frame, std::uint64_t rx_time_us) {
    if (frame.extended || frame.remote || frame.fd) return RxVerdict::UnknownId;
    const std::uint32_t i = index_of(frame.id);
    if (i >= N) return RxVerdict::UnknownId;
    return detail::check_frame(rows_[i], entries_[i], frame, rx_time_us);
  }

  /// The entry of row i (an empty, never-seen entry for i >= N).
  const RxCheckEntry& entry(std::uint32_t i) const {
    return i < N ? entries_[i] : detail::kNeverSeen;
  }

  // Times: a now_us earlier than the last accepted frame's receive time makes
  // the input stale and missing (the time base cannot be trusted for it; never
  // fresh: a saturated elapsed time of 0 would keep it fresh for as long as
  // the clock stays behind); earlier than the last rejected frame's, an
  // elapsed time of 0.

  /// now_us - last_accept_us > the row's stale_after_us (30 ms), now_us <
  /// last_accept_us, or never seen.
  bool stale(std::uint32_t i, std::uint64_t now_us) const {
    const RxCheckEntry& e = entry(i);
    return !e.seen || now_us < e.last_accept_us ||
           now_us - e.last_accept_us > row(i).stale_after_us;
  }
  /// now_us - last_accept_us > the row's missing_after_us (100 ms), now_us <
  /// last_accept_us, or never seen.
  bool missing(std::uint32_t i, std::uint64_t now_us) const {
    const RxCheckEntry& e = entry(i);
    return !e.seen || now_us < e.last_accept_us ||
           now_us - e.last_accept_us > row(i).missing_after_us;
  }
  /// A frame of row i was rejected within its missing_after_us (100 ms).
  bool rejected_recently(std::uint32_t i, std::uint64_t now_us) const {
    const RxCheckEntry& e = entry(i);
    return e.rejected_any && detail::elapsed(now_us, e.last_reject_us) <= row(i).missing_after_us;
  }

  void reset() {
    for (RxCheckEntry& e : entries_) e = RxCheckEntry{};
  }

 private:
  const RxFrameRow* rows_;
  RxCheckEntry entries_[N] = {};
};

/// The receive checks of the CAN matrix's inputs (kRxFrames), indexed by RxMsg.
class RxCheckTable : public RxChecks<kRxMsgCount> {
 public:
  constexpr RxCheckTable() : RxChecks<kRxMsgCount>(kRxFrames) {}

  using RxChecks<kRxMsgCount>::entry;
  using RxChecks<kRxMsgCount>::stale;
  using RxChecks<kRxMsgCount>::missing;
  using RxChecks<kRxMsgCount>::rejected_recently;

  /// The entry of msg (an empty, never-seen entry for RxMsg::Count or beyond).
  const RxCheckEntry& entry(RxMsg msg) const { return entry(idx(msg)); }
  bool stale(RxMsg msg, std::uint64_t now_us) const { return stale(idx(msg), now_us); }
  bool missing(RxMsg msg, std::uint64_t now_us) const { return missing(idx(msg), now_us); }
  bool rejected_recently(RxMsg msg, std::uint64_t now_us) const {
    return rejected_recently(idx(msg), now_us);
  }

 private:
  static constexpr std::uint32_t idx(RxMsg m) { return static_cast<std::uint32_t>(m); }
};

}  // namespace betamu::protocol
