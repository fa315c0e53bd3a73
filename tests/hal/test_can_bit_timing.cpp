// The HAL's CAN bit timing calculator (hal/include/betamu/hal/can_bit_timing.hpp)
// against known answers: the bxCAN of the production board; the timings Linux's
// can_calc_bittiming chose for an SJA1000 (Linux 6.1.195 of Debian 12 under
// QEMU, its kvaser_pci device: `ip link set can0 type can bitrate R
// sample-point S`, then `ip -details link show can0`, clock 8 MHz); the
// kernel's search worked by hand for the MCP2515's and the FlexCAN's limits
// (their drivers' can_bittiming_const); then, over a grid of clocks and rates,
// an exhaustive search of every timing the limits allow.
#include <cstdint>

#include "betamu/hal/can_bit_timing.hpp"

#include <CppUTest/TestHarness.h>

using betamu::hal::can_calc_bit_timing;
using betamu::hal::CanBitTiming;
using betamu::hal::CanTimingLimits;

namespace {

// {tseg1_min, tseg1_max, tseg2_min, tseg2_max, sjw_max, brp_min, brp_max, brp_inc}
constexpr CanTimingLimits kBxCan{1, 16, 1, 8, 4, 1, 1024, 1};    // RM0090 CAN_BTR
constexpr CanTimingLimits kSja1000{1, 16, 1, 8, 4, 1, 64, 1};    // Linux sja1000 driver
constexpr CanTimingLimits kMcp2515{3, 16, 2, 8, 4, 1, 64, 1};    // Linux mcp251x driver
constexpr CanTimingLimits kFlexCan{4, 16, 2, 8, 4, 1, 256, 1};   // Linux flexcan driver

void check_timing(const CanBitTiming& t, std::uint32_t brp, std::uint32_t tseg1,
                  std::uint32_t tseg2, std::uint32_t sp_permille, std::uint32_t tq_ns) {
  UNSIGNED_LONGS_EQUAL(brp, t.prescaler);
  UNSIGNED_LONGS_EQUAL(tseg1, t.tseg1);
  UNSIGNED_LONGS_EQUAL(tseg2, t.tseg2);
  UNSIGNED_LONGS_EQUAL(sp_permille, t.sample_point_permille());
  UNSIGNED_LONGS_EQUAL(tq_ns, t.tq_ns());
}

}  // namespace

TEST_GROUP(can_bit_timing){};

TEST(can_bit_timing, bxcan_500k_from_42mhz_apb1) {
  // 84 clocks per bit: 87.5 % is not reachable; 14 tq (85.7 %) is the nearest
  // below it (21 tq would need BS1 17 > 16; 12 tq give 83.3 %).
  constexpr CanBitTiming t = can_calc_bit_timing(kBxCan, 42000000u, 500000u, 875u);
  static_assert(t.exact(500000u), "a compile-time constant");
  check_timing(t, 6, 11, 2, 857, 142);
  UNSIGNED_LONGS_EQUAL(2, t.sjw);  // as wide as BS2 allows
  UNSIGNED_LONGS_EQUAL(14, t.quanta());
  UNSIGNED_LONGS_EQUAL(500000, t.bitrate());
  CHECK(t.within(kBxCan));
}

TEST(can_bit_timing, linux_results_for_the_sja1000_at_8mhz) {
  // What the kernel printed, "tq T prop-seg P phase-seg1 S1 phase-seg2 S2
  // brp B" (tseg1 = P + S1), for each rate and sample point:
  // 500k 0.875: tq 125 prop-seg 6 phase-seg1 7 phase-seg2 2 brp 1.
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 500000u, 875u), 1, 13, 2, 875, 125);
  // 125k 0.875: tq 500, 6 + 7, 2, brp 4; 250k: tq 250, brp 2; 50k: tq 1250, brp 10.
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 125000u, 875u), 4, 13, 2, 875, 500);
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 250000u, 875u), 2, 13, 2, 875, 250);
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 50000u, 875u), 10, 13, 2, 875, 1250);
  // 1M 0.75: tq 125, 2 + 3, 2, brp 1. 1M 0.875: tq 125, 3 + 3, 1, brp 1.
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 1000000u, 750u), 1, 5, 2, 750, 125);
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 1000000u, 875u), 1, 6, 1, 875, 125);
  // 800k 0.8: tq 125, 3 + 4, 2, brp 1.
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 800000u, 800u), 1, 7, 2, 800, 125);
  // 20k 0.875, 400 clocks: 25 tq would put the sample point at 68 % (TSEG1
  // <= 16), 20 tq at 85 %; the kernel took 16 tq: tq 3125, 6 + 7, 2, brp 25.
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 20000u, 875u), 25, 13, 2, 875, 3125);
  // Below the target, ties to more quanta. 500k 0.8: 16 tq give 75 % (81.2 %
  // is above), 8 tq 75 % too: the kernel kept 16, tq 125, 5 + 6, 4, brp 1.
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 500000u, 800u), 1, 11, 4, 750, 125);
  // 250k 0.9: 87.5 % (93.7 % is above): tq 250, 6 + 7, 2, brp 2.
  check_timing(can_calc_bit_timing(kSja1000, 8000000u, 250000u, 900u), 2, 13, 2, 875, 250);
  // Where they differ: 83 333 bit/s, for which the kernel took brp 6 x 16 tq
  // (83 333.3 bit/s, equal once rounded down to an integer), is not exact:
  // refused here, as every rate that is not (the kernel also takes up to 5 %).
  UNSIGNED_LONGS_EQUAL(0, can_calc_bit_timing(kSja1000, 8000000u, 83333u, 875u).prescaler);
}

TEST(can_bit_timing, linux_results_for_the_mcp2515_where_tseg2_min_binds) {
  // 1 Mbit/s from 8 MHz at a target of 87.5 %: 8 tq, and TSEG2 >= 2 leaves 75 %.
  check_timing(can_calc_bit_timing(kMcp2515, 8000000u, 1000000u, 875u), 1, 5, 2, 750, 125);
  check_timing(can_calc_bit_timing(kMcp2515, 8000000u, 500000u, 875u), 1, 13, 2, 875, 125);
}

TEST(can_bit_timing, linux_results_for_the_flexcan_at_40mhz) {
  check_timing(can_calc_bit_timing(kFlexCan, 40000000u, 500000u, 875u), 5, 13, 2, 875, 125);
  check_timing(can_calc_bit_timing(kFlexCan, 40000000u, 1000000u, 750u), 2, 14, 5, 750, 50);
}

TEST(can_bit_timing, the_prescaler_step_is_honoured) {
  CanTimingLimits even = kSja1000;
  even.brp_inc = 2;  // only even prescalers: 500k from 8 MHz needs 8 tq of 2 clocks
  const CanBitTiming t = can_calc_bit_timing(even, 8000000u, 500000u, 875u);
  check_timing(t, 2, 6, 1, 875, 250);
  CHECK(t.within(even));
}

TEST(can_bit_timing, no_exact_rate_no_timing) {
  const CanBitTiming t = can_calc_bit_timing(kBxCan, 42000000u, 333333u, 875u);
  UNSIGNED_LONGS_EQUAL(0, t.prescaler);
  CHECK_FALSE(t.within(kBxCan));
  UNSIGNED_LONGS_EQUAL(0, t.bitrate());
  UNSIGNED_LONGS_EQUAL(0, can_calc_bit_timing(kBxCan, 42000000u, 0u, 875u).prescaler);
  // Too fast for the clock: fewer clocks per bit than the fewest quanta.
  UNSIGNED_LONGS_EQUAL(0, can_calc_bit_timing(kFlexCan, 4000000u, 1000000u, 875u).prescaler);
  // A prescaler out of range: 10 kbit/s from 80 MHz needs at least 320 > 256.
  UNSIGNED_LONGS_EQUAL(0, can_calc_bit_timing(kFlexCan, 80000000u, 10000u, 875u).prescaler);
}

TEST(can_bit_timing, best_of_every_timing_the_limits_allow) {
  // Exhaustive search: every prescaler and segment pair; the calculator's
  // answer must be exact, within the limits, at or below the target, and no
  // other exact timing closer to the target from below (ties: more quanta).
  const CanTimingLimits limits[] = {kBxCan, kSja1000, kMcp2515, kFlexCan};
  const std::uint32_t clocks[] = {8000000u, 16000000u, 24000000u, 36000000u,
                                  40000000u, 42000000u, 45000000u, 80000000u};
  const std::uint32_t rates[] = {10000u, 20000u, 50000u, 125000u, 250000u,
                                 500000u, 800000u, 1000000u};
  const std::uint32_t targets[] = {750u, 800u, 875u};
  std::uint32_t found = 0;
  for (const CanTimingLimits& l : limits) {
    for (std::uint32_t clock : clocks) {
      for (std::uint32_t rate : rates) {
        for (std::uint32_t target : targets) {
          const CanBitTiming t = can_calc_bit_timing(l, clock, rate, target);
          std::uint32_t best_err = 0xFFFFFFFFu;
          std::uint32_t best_tq = 0;
          for (std::uint32_t brp = l.brp_min; brp <= l.brp_max; brp += l.brp_inc) {
            for (std::uint32_t s1 = l.tseg1_min; s1 <= l.tseg1_max; ++s1) {
              for (std::uint32_t s2 = l.tseg2_min; s2 <= l.tseg2_max; ++s2) {
                const CanBitTiming c{clock, brp, s1, s2, 1};
                if (!c.exact(rate) || c.sample_point_permille() > target) continue;
                const std::uint32_t err = target - c.sample_point_permille();
                if (err < best_err || (err == best_err && c.quanta() > best_tq)) {
                  best_err = err;
                  best_tq = c.quanta();
                }
              }
            }
          }
          if (best_tq == 0u) {
            UNSIGNED_LONGS_EQUAL(0, t.prescaler);
            continue;
          }
          ++found;
          CHECK(t.within(l));
          CHECK(t.exact(rate));
          UNSIGNED_LONGS_EQUAL(target - best_err, t.sample_point_permille());
          UNSIGNED_LONGS_EQUAL(best_tq, t.quanta());
          UNSIGNED_LONGS_EQUAL(t.tseg2 < l.sjw_max ? t.tseg2 : l.sjw_max, t.sjw);
        }
      }
    }
  }
  UNSIGNED_LONGS_EQUAL(675, found);  // of the 768 cases; the rest have no exact timing
}
