// Receive checks in front of the control task: one entry per input frame of
// the CAN matrix (seen, last accepted time, last counter, failure counts),
// deciding accept or reject exactly as ../shared/spec/can-matrix.md says:
//
// - reject when len != 8 (BadDlc), CRC mismatch (BadCrc), or the counter equals
//   the previous accepted counter of that id (RepeatedCounter, always);
// - a counter step of more than 1 is accepted, the frames in between are lost;
// - when the previous accepted frame is older than 100 ms, the next good frame
//   is accepted whatever its counter step (resynchronisation) and the frames
//   lost are round(gap / 10 ms) - 1 (a gap of exactly 100 ms still uses the
//   counter);
// - an unknown id, or an extended, remote or FD frame, changes no entry.
// Counts saturate at 2^32 - 1.
// Allocation-free; usable on the ECU.
#pragma once

#include <cstdint>

#include "betamu/hal/can_frame.hpp"

namespace betamu::protocol {

/// The input frames, in the matrix's order.
enum class RxMsg : std::uint8_t {
  Imu = 0,
  Steering,
  WheelSpeedFront,
  WheelSpeedRear,
  MotorCurrentFront,
  MotorCurrentRear,
  GroundSpeed,
  Count
};
inline constexpr std::uint32_t kRxMsgCount = static_cast<std::uint32_t>(RxMsg::Count);

enum class RxVerdict : std::uint8_t {
  Accepted = 0,
  UnknownId,        ///< not an input frame of the matrix (also extended, remote or FD frames)
  BadDlc,           ///< len != 8
  BadCrc,           ///< CRC mismatch
  RepeatedCounter,  ///< counter equals the last accepted one (stuck sender)
};

inline constexpr std::uint64_t kStaleAfterUs = 30000;    ///< stale: no accepted frame for > 30 ms
inline constexpr std::uint64_t kMissingAfterUs = 100000; ///< missing: > 100 ms (or never)
inline constexpr std::uint64_t kResyncAfterUs = 100000;  ///< counter resynchronisation gap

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
/// The identifier of an input frame.
std::uint32_t rx_id_of(RxMsg msg);

class RxCheckTable {
 public:
  /// Checks one received frame at its receive time rx_time_us and updates the
  /// entry. Unknown identifiers change no entry.
  RxVerdict check(const hal::CanFrame& frame, std::uint64_t rx_time_us);

  /// The entry of msg (an empty, never-seen entry for RxMsg::Count or beyond).
  const RxCheckEntry& entry(RxMsg msg) const;

  // Times: a now_us earlier than the last accepted frame's receive time makes
  // the input stale and missing (the time base cannot be trusted for it; never
  // fresh); earlier than the last rejected frame's, an elapsed time of 0.

  /// now_us - last_accept_us > 30 ms, now_us < last_accept_us, or never seen.
  bool stale(RxMsg msg, std::uint64_t now_us) const;
  /// now_us - last_accept_us > 100 ms, now_us < last_accept_us, or never seen.
  bool missing(RxMsg msg, std::uint64_t now_us) const;
  /// A frame of msg was rejected within the last 100 ms: now_us - last_reject_us <= 100 ms.
  bool rejected_recently(RxMsg msg, std::uint64_t now_us) const;

  void reset();

 private:
  RxCheckEntry entries_[kRxMsgCount] = {};
};

}  // namespace betamu::protocol
