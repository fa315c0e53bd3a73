// bxCAN bit timing (RM0090 32.7.7 "Bit timing"): what the controller's CAN_BTR
// allows, as limits for the HAL's one calculator (betamu/hal/can_bit_timing.hpp),
// and the register value of a timing. One bit = SYNC_SEG (1 tq) + BS1 (TS1 + 1,
// 1..16 tq) + BS2 (TS2 + 1, 1..8 tq), tq = (BRP + 1) / f_APB1; SJW 1..4 tq.
// The clock is the board's (hal/<board>: APB1), not the driver's.
#pragma once

#include <cstdint>

#include "betamu/drivers/bxcan_regs.hpp"
#include "betamu/hal/can_bit_timing.hpp"

namespace betamu::drivers::bxcan {

/// A bxCAN timing: tseg1 is BS1, tseg2 BS2.
using BitTiming = hal::CanBitTiming;

/// CAN_BTR's ranges: TS1 4 bits, TS2 3 bits, SJW 2 bits, BRP 10 bits, each
/// value + 1.
inline constexpr hal::CanTimingLimits kTimingLimits{
    1u, 16u,    // BS1, tq
    1u, 8u,     // BS2, tq
    4u,         // SJW, tq
    1u, 1024u,  // BRP + 1
    1u};

/// The timing is one CAN_BTR can hold.
constexpr bool timing_valid(const BitTiming& t) { return t.within(kTimingLimits); }

/// The CAN_BTR value of a valid timing (normal mode: LBKM and SILM clear).
constexpr std::uint32_t btr(const BitTiming& t) {
  return ((t.sjw - 1u) << kBtrSjwShift) | ((t.tseg2 - 1u) << kBtrTs2Shift) |
         ((t.tseg1 - 1u) << kBtrTs1Shift) | ((t.prescaler - 1u) & kBtrBrpMask);
}

/// The bxCAN timing for `bitrate` from the APB1 clock `clock_hz`: the HAL's
/// calculator over kTimingLimits (exact bit rate, sample point closest to
/// target_permille at or below it, more quanta on a tie); invalid when no
/// exact timing exists.
constexpr BitTiming compute_bit_timing(std::uint32_t clock_hz, std::uint32_t bitrate,
                                       std::uint32_t target_permille = 875u) {
  return hal::can_calc_bit_timing(kTimingLimits, clock_hz, bitrate, target_permille);
}

}  // namespace betamu::drivers::bxcan
