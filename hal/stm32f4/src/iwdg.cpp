#include "betamu/hal/stm32f4/iwdg.hpp"

#include "betamu/hal/cortexm/mmio.hpp"

namespace betamu::hal::stm32f4 {

namespace {

using cortexm::reg32;

// RM0090 21.4 IWDG registers.
constexpr std::uintptr_t kIwdg = 0x40003000u;
constexpr std::uintptr_t kKr = kIwdg + 0x00u;
constexpr std::uintptr_t kPr = kIwdg + 0x04u;
constexpr std::uintptr_t kRlr = kIwdg + 0x08u;
constexpr std::uintptr_t kSr = kIwdg + 0x0Cu;
constexpr std::uint32_t kKeyUnlock = 0x5555u;
constexpr std::uint32_t kKeyReload = 0xAAAAu;
constexpr std::uint32_t kKeyStart = 0xCCCCu;
constexpr std::uint32_t kSrPvuRvu = 3u;
constexpr std::uintptr_t kDbgmcuApb1Fz = 0xE0042008u;  // RM0090 38.16.4
constexpr std::uint32_t kDbgIwdgStop = 1u << 12;

// 50 ms: divider 4 (8 kHz), 400 counts; 1 s: divider 8, 4000 counts.
static_assert(iwdg_setting(50).pr == 0u && iwdg_setting(50).rlr == 399u);
static_assert(iwdg_setting(1000).pr == 1u && iwdg_setting(1000).rlr == 3999u);

}  // namespace

bool iwdg_start(std::uint32_t timeout_ms, std::uint32_t polls) {
  const IwdgSetting s = iwdg_setting(timeout_ms);
  // Frozen while a debugger halts the core (no effect without one).
  reg32(kDbgmcuApb1Fz) |= kDbgIwdgStop;
  // Start first (this also starts the LSI), then unlock PR/RLR, write them,
  // wait until both updates reached the LSI domain, reload.
  reg32(kKr) = kKeyStart;
  reg32(kKr) = kKeyUnlock;
  reg32(kPr) = s.pr;
  reg32(kRlr) = s.rlr;
  bool done = false;
  for (std::uint32_t i = 0; i < polls && !done; ++i) done = (reg32(kSr) & kSrPvuRvu) == 0u;
  reg32(kKr) = kKeyReload;
  return done;
}

void iwdg_kick() { reg32(kKr) = kKeyReload; }

}  // namespace betamu::hal::stm32f4
