// betamu HAL: CAN bit timing, one calculator over any controller's limits.
//
// One bit = SYNC_SEG (1 tq) + TSEG1 (PROP_SEG + PHASE_SEG1) + TSEG2
// (PHASE_SEG2) time quanta, tq = prescaler / f_clock; the sample point is at
// the end of TSEG1 (ISO 11898-1). A controller driver states what its
// registers allow (CanTimingLimits: drivers/bxcan/bxcan_timing.hpp for the
// bxCAN) and the board its clock; can_calc_bit_timing() picks the timing.
//
// The rule (the choice Linux's can_calc_bittiming makes whenever an exact bit
// rate exists; it also accepts a rate that matches once rounded down to an
// integer, 83 333 bit/s as 83 333.3, and rates up to 5 % off; this calculator
// does not):
//   - only timings whose bit rate is exact (clock = rate * prescaler * tq);
//   - among them, the sample point closest to the target at or below it
//     (a later sample point shortens the time left for the phase error,
//     PHASE_SEG2; CiA 301 recommends 87.5 % up to 500 kbit/s);
//   - on a tie, the most time quanta per bit (the finest resynchronisation);
//   - SJW as large as TSEG2 and the controller allow (the widest phase
//     correction; the kernel's default is smaller, which is why sjw is not
//     part of the comparison with it).
// No timing: prescaler 0 (valid() false). Constexpr: a board's timing is a
// compile-time constant checked by static_assert; bounded loops, no heap.
#pragma once

#include <cstdint>

namespace betamu::hal {

/// What a controller's bit timing registers allow, time quanta (tq) and
/// prescaler steps. Every minimum at least 1.
struct CanTimingLimits {
  std::uint32_t tseg1_min = 1;  ///< TSEG1 (PROP_SEG + PHASE_SEG1), tq
  std::uint32_t tseg1_max = 1;
  std::uint32_t tseg2_min = 1;  ///< TSEG2 (PHASE_SEG2), tq
  std::uint32_t tseg2_max = 1;
  std::uint32_t sjw_max = 1;    ///< resynchronisation jump width, tq (minimum 1)
  std::uint32_t brp_min = 1;    ///< clock prescaler (tq = brp / f_clock)
  std::uint32_t brp_max = 1;
  std::uint32_t brp_inc = 1;    ///< prescaler step (1: any value)
};

/// One bit timing: clock, prescaler and segments.
struct CanBitTiming {
  std::uint32_t clock_hz = 0;   ///< the controller's clock, Hz
  std::uint32_t prescaler = 0;  ///< brp (0: no timing found)
  std::uint32_t tseg1 = 0;      ///< PROP_SEG + PHASE_SEG1, tq
  std::uint32_t tseg2 = 0;      ///< PHASE_SEG2, tq
  std::uint32_t sjw = 0;        ///< resynchronisation jump width, tq

  /// Inside the limits (and sjw <= tseg2, as ISO 11898-1 requires).
  constexpr bool within(const CanTimingLimits& l) const {
    return prescaler >= l.brp_min && prescaler <= l.brp_max && l.brp_inc != 0u &&
           prescaler % l.brp_inc == 0u && tseg1 >= l.tseg1_min && tseg1 <= l.tseg1_max &&
           tseg2 >= l.tseg2_min && tseg2 <= l.tseg2_max && sjw >= 1u && sjw <= l.sjw_max &&
           sjw <= tseg2;
  }
  /// Time quanta per bit.
  constexpr std::uint32_t quanta() const { return 1u + tseg1 + tseg2; }
  /// Bit rate, bit/s (rounded down; 0 without a prescaler).
  constexpr std::uint32_t bitrate() const {
    return prescaler == 0u ? 0u
                           : static_cast<std::uint32_t>(clock_hz /
                                                        (static_cast<std::uint64_t>(prescaler) * quanta()));
  }
  /// True when clock_hz / (prescaler * quanta) is exactly `rate`.
  constexpr bool exact(std::uint32_t rate) const {
    return prescaler != 0u &&
           static_cast<std::uint64_t>(rate) * prescaler * quanta() == clock_hz;
  }
  /// Sample point, per mille of the bit time (rounded down).
  constexpr std::uint32_t sample_point_permille() const {
    return prescaler == 0u ? 0u : (1u + tseg1) * 1000u / quanta();
  }
  /// The time quantum, ns (rounded down).
  constexpr std::uint32_t tq_ns() const {
    return clock_hz == 0u ? 0u
                          : static_cast<std::uint32_t>(static_cast<std::uint64_t>(prescaler) *
                                                       1000000000ull / clock_hz);
  }
};

/// The timing for `bitrate` from `clock_hz` within `l` (the rule above), the
/// sample point target in per mille (CiA: 875 up to 500 kbit/s). prescaler 0
/// when no exact timing exists. At most (tseg1_max + tseg2_max) x tseg2_max
/// steps.
constexpr CanBitTiming can_calc_bit_timing(const CanTimingLimits& l, std::uint32_t clock_hz,
                                           std::uint32_t bitrate,
                                           std::uint32_t target_permille = 875u) {
  CanBitTiming best{};
  if (bitrate == 0u || clock_hz == 0u || l.brp_inc == 0u || l.tseg1_min == 0u ||
      l.tseg2_min == 0u || l.sjw_max == 0u) {
    return best;
  }
  std::uint32_t best_err = 0xFFFFFFFFu;
  const std::uint32_t tq_max = 1u + l.tseg1_max + l.tseg2_max;
  const std::uint32_t tq_min = 1u + l.tseg1_min + l.tseg2_min;
  for (std::uint32_t tq = tq_max; tq >= tq_min; --tq) {  // more quanta first: they win ties
    const std::uint64_t per_bit = static_cast<std::uint64_t>(bitrate) * tq;
    if (clock_hz % per_bit != 0u) continue;  // not exact
    const std::uint64_t brp = clock_hz / per_bit;
    if (brp < l.brp_min || brp > l.brp_max || brp % l.brp_inc != 0u) continue;
    for (std::uint32_t tseg2 = l.tseg2_min; tseg2 <= l.tseg2_max && tseg2 + 1u < tq; ++tseg2) {
      const std::uint32_t tseg1 = tq - 1u - tseg2;
      if (tseg1 < l.tseg1_min || tseg1 > l.tseg1_max) continue;
      const std::uint32_t sp = (tq - tseg2) * 1000u / tq;
      if (sp > target_permille) continue;  // at or below the target only
      const std::uint32_t err = target_permille - sp;
      if (err < best_err) {  // strict: on a tie the larger tq (found first) stays
        best_err = err;
        const std::uint32_t sjw = tseg2 < l.sjw_max ? tseg2 : l.sjw_max;
        best = CanBitTiming{clock_hz, static_cast<std::uint32_t>(brp), tseg1, tseg2, sjw};
      }
    }
  }
  return best;
}

}  // namespace betamu::hal
