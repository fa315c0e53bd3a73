// bxCAN bit timing, computed at compile time from the peripheral clock
// (RM0090 32.7.7 "Bit timing"): one bit = SYNC_SEG (1 tq) + BS1 (1..16 tq) +
// BS2 (1..8 tq), tq = (BRP + 1) / f_APB1; the sample point is at the end of
// BS1. The search takes the exact bit rate with the sample point closest to
// the target (CiA 301: 87.5 %), more time quanta on a tie.
#pragma once

#include <cstdint>

#include "betamu/drivers/bxcan_regs.hpp"

namespace betamu::drivers::bxcan {

struct BitTiming {
  std::uint32_t clock_hz = 0;   ///< peripheral clock (APB1), Hz
  std::uint32_t prescaler = 0;  ///< BRP + 1, 1..1024 (0: no timing found)
  std::uint32_t bs1 = 0;        ///< time segment 1, tq (1..16)
  std::uint32_t bs2 = 0;        ///< time segment 2, tq (1..8)
  std::uint32_t sjw = 0;        ///< resynchronisation jump width, tq (1..4)

  constexpr bool valid() const {
    return prescaler >= 1u && prescaler <= 1024u && bs1 >= 1u && bs1 <= 16u && bs2 >= 1u &&
           bs2 <= 8u && sjw >= 1u && sjw <= 4u && sjw <= bs2;
  }
  /// Time quanta per bit.
  constexpr std::uint32_t quanta() const { return 1u + bs1 + bs2; }
  /// Bit rate, bit/s (rounded down).
  constexpr std::uint32_t bitrate() const {
    return valid() ? clock_hz / (prescaler * quanta()) : 0u;
  }
  /// True when clock_hz / (prescaler * quanta) is exactly `rate`.
  constexpr bool exact(std::uint32_t rate) const {
    return valid() && static_cast<std::uint64_t>(rate) * prescaler * quanta() == clock_hz;
  }
  /// Sample point, per mille of the bit time.
  constexpr std::uint32_t sample_point_permille() const {
    return valid() ? (1u + bs1) * 1000u / quanta() : 0u;
  }
  /// The CAN_BTR value (normal mode: LBKM and SILM clear).
  constexpr std::uint32_t btr() const {
    return ((sjw - 1u) << kBtrSjwShift) | ((bs2 - 1u) << kBtrTs2Shift) |
           ((bs1 - 1u) << kBtrTs1Shift) | ((prescaler - 1u) & kBtrBrpMask);
  }
};

/// The timing for `bitrate` from `clock_hz` with the sample point closest to
/// target_permille; prescaler 0 (invalid) when no exact timing exists.
constexpr BitTiming compute_bit_timing(std::uint32_t clock_hz, std::uint32_t bitrate,
                                       std::uint32_t target_permille = 875u) {
  BitTiming best{};
  std::uint32_t best_err = 0xFFFFFFFFu;
  if (bitrate == 0u) return best;
  for (std::uint32_t tq = 25u; tq >= 8u; --tq) {
    const std::uint64_t per_bit = static_cast<std::uint64_t>(bitrate) * tq;
    if (clock_hz % per_bit != 0u) continue;
    const std::uint64_t pre = clock_hz / per_bit;
    if (pre < 1u || pre > 1024u) continue;
    for (std::uint32_t bs2 = 1u; bs2 <= 8u; ++bs2) {
      const std::uint32_t bs1 = tq - 1u - bs2;
      if (bs1 < 1u || bs1 > 16u) continue;
      const std::uint32_t sp = (1u + bs1) * 1000u / tq;
      const std::uint32_t err = sp > target_permille ? sp - target_permille : target_permille - sp;
      if (err < best_err) {  // strict: on a tie the larger tq (found first) stays
        best_err = err;
        best = BitTiming{clock_hz, static_cast<std::uint32_t>(pre), bs1, bs2, bs2 < 4u ? bs2 : 4u};
      }
    }
  }
  return best;
}

/// The ECU's CAN clock: APB1 = HCLK / 4 = 42 MHz at SYSCLK 168 MHz.
inline constexpr std::uint32_t kApb1Hz = 42000000u;
inline constexpr std::uint32_t kBitrate = 500000u;
inline constexpr BitTiming kTiming500k = compute_bit_timing(kApb1Hz, kBitrate);

static_assert(kTiming500k.valid(), "no bxCAN bit timing for 500 kbit/s from APB1");
static_assert(kTiming500k.exact(kBitrate), "500 kbit/s must be exact, not rounded");
// 42 MHz / 500 kbit/s = 84 clocks per bit; no tq count in 8..25 that divides
// 84 is a multiple of 8, so 87.5 % itself is not reachable: 14 tq (BRP 6,
// BS1 11, BS2 2) give 85.7 %, the nearest. CiA's tolerance window for 500
// kbit/s is 85..90 %.
static_assert(kTiming500k.sample_point_permille() >= 850u &&
                  kTiming500k.sample_point_permille() <= 900u,
              "sample point outside 85..90 %");

}  // namespace betamu::drivers::bxcan
