// On-target cases of the self-test for the ECU's driver-level code: the bxCAN
// bit-timing search and the SPSC ring (with the Cortex-M4's atomics), and the
// replay image's candump line parser/formatter, on the target compiler.
#include <cstdint>
#include <cstring>

#include "betamu/drivers/bxcan.hpp"
#include "betamu/drivers/spsc_ring.hpp"
#include "driver_tests.hpp"
#include "candump_line.hpp"

namespace betamu::ecu {

namespace bx = betamu::drivers::bxcan;

void test_bxcan_timing(Context& ctx) {
  // Computed at run time here (volatile inputs), not only by the compiler.
  volatile std::uint32_t clock = 42000000u;
  volatile std::uint32_t rate = 500000u;
  const bx::BitTiming t = bx::compute_bit_timing(clock, rate);
  ECU_CHECK(ctx, t.prescaler == 6u && t.tseg1 == 11u && t.tseg2 == 2u && t.sjw == 2u);
  ECU_CHECK(ctx, t.exact(500000u) && t.sample_point_permille() == 857u);
  ECU_CHECK(ctx, bx::btr(t) == 0x011A0005u);
  volatile std::uint32_t odd = 333333u;
  ECU_CHECK(ctx, !bx::timing_valid(bx::compute_bit_timing(clock, odd)));
}

void test_spsc_ring(Context& ctx) {
  static betamu::drivers::SpscRing<bx::RxEntry, 8> ring;
  bx::RxEntry e;
  std::uint32_t bad = 0;
  for (std::uint32_t round = 0; round < 100; ++round) {  // the 32-bit indices wrap the slots often
    for (std::uint32_t i = 0; i < 8; ++i) {
      e.id = round * 8u + i;
      e.time_us = 1000000ull * round + i;
      if (!ring.push(e)) ++bad;
    }
    if (ring.push(e)) ++bad;  // full
    for (std::uint32_t i = 0; i < 8; ++i) {
      bx::RxEntry out;
      if (!ring.pop(out) || out.id != round * 8u + i || out.time_us != 1000000ull * round + i) ++bad;
    }
    bx::RxEntry none;
    if (ring.pop(none)) ++bad;
  }
  ECU_CHECK(ctx, bad == 0u);
}

void test_candump_line(Context& ctx) {
  const char line[] = "(1700000000.000533) vcan0 120#5A02500200003080";
  LogLine l;
  ECU_CHECK(ctx, parse_candump_line(line, static_cast<std::uint32_t>(std::strlen(line)), l));
  ECU_CHECK(ctx, l.time_us == 1700000000000533ull && l.frame.id == 0x120u && l.frame.len == 8u);
  ECU_CHECK(ctx, l.frame.data[0] == 0x5Au && l.frame.data[7] == 0x80u && !l.frame.extended);
  char out[80];
  const std::uint32_t n = format_candump_line(l.time_us, l.iface, l.frame, out, sizeof out);
  ECU_CHECK(ctx, n == sizeof(line) && std::memcmp(out, line, sizeof(line) - 1u) == 0 &&
                     out[n - 1u] == '\n');
}

}  // namespace betamu::ecu
