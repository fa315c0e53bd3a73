#include "cycle_counter.hpp"

#include "betamu/hal/cortexm/mmio.hpp"

namespace betamu::ecu {
namespace {

using hal::cortexm::reg32;
constexpr std::uint32_t kSystCsr = 0xE000E010u;
constexpr std::uint32_t kSystRvr = 0xE000E014u;
constexpr std::uint32_t kSystCvr = 0xE000E018u;

}  // namespace

void CycleCounter::start() {
  reg32(kSystCsr) = 0u;
  reg32(kSystRvr) = 0x00FFFFFFu;
  reg32(kSystCvr) = 0u;          // any write clears it; reloads on the next tick
  reg32(kSystCsr) = (1u << 2) | 1u;  // CLKSOURCE = processor clock, ENABLE, no TICKINT
}

std::uint32_t CycleCounter::now() { return reg32(kSystCvr) & 0x00FFFFFFu; }

std::uint32_t CycleCounter::calibrate_milli_insns_per_tick() {
  constexpr std::uint32_t kIterations = 100000u;
  std::uint32_t n = kIterations;
  const std::uint32_t t0 = now();
  __asm__ volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      : "+r"(n)
      :
      : "cc");
  const std::uint32_t t1 = now();
  const std::uint32_t ticks = elapsed(t0, t1);
  if (ticks == 0u) {
    return 0u;
  }
  const std::uint64_t insns = 2ull * kIterations;
  return static_cast<std::uint32_t>((insns * 1000ull + ticks / 2u) / ticks);
}

}  // namespace betamu::ecu
