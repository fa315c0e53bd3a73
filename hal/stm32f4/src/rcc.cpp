#include "betamu/hal/stm32f4/rcc.hpp"

#include "betamu/hal/cortexm/mmio.hpp"
#include "rcc_regs.hpp"

namespace betamu::hal::stm32f4 {

namespace {

using cortexm::reg32;
using namespace rcc_regs;

// RM0090 5.4 (PWR), 3.9 (FLASH) register addresses (RCC: rcc_regs.hpp).
constexpr std::uintptr_t kPwrCr = 0x40007000u;
constexpr std::uintptr_t kFlashAcr = 0x40023C00u;

constexpr std::uint32_t kCrHseon = 1u << 16;
constexpr std::uint32_t kCrHserdy = 1u << 17;
constexpr std::uint32_t kCrHsebyp = 1u << 18;
constexpr std::uint32_t kCrPllon = 1u << 24;
constexpr std::uint32_t kCrPllrdy = 1u << 25;
constexpr std::uint32_t kApb1enrPwren = 1u << 28;
constexpr std::uint32_t kPwrCrVos = 1u << 14;  // regulator scale 1 (up to 168 MHz)
constexpr std::uint32_t kAcrLatencyMask = 7u;
constexpr std::uint32_t kAcrPrften = 1u << 8;
constexpr std::uint32_t kAcrIcen = 1u << 9;
constexpr std::uint32_t kAcrDcen = 1u << 10;
constexpr std::uint32_t kPllcfgrSrcHse = 1u << 22;
constexpr std::uint32_t kCfgrSwMask = 3u;
constexpr std::uint32_t kCfgrSwPll = 2u;
constexpr std::uint32_t kCfgrSwsShift = 2;
constexpr std::uint32_t kCfgrHpreShift = 4;    // 0xxx: /1
constexpr std::uint32_t kCfgrPpre1Shift = 10;  // 101: /4
constexpr std::uint32_t kCfgrPpre2Shift = 13;  // 100: /2
constexpr std::uint32_t kCsrRmvf = 1u << 24;

constexpr std::uint32_t ppre_bits(std::uint32_t div) {
  return div == 1u ? 0u : div == 2u ? 4u : div == 4u ? 5u : div == 8u ? 6u : 7u;
}
static_assert(ppre_bits(kApb1Div) == 5u && ppre_bits(kApb2Div) == 4u);

constexpr std::uint32_t kPllcfgr = kPllM | (kPllN << 6) | (((kPllP / 2u) - 1u) << 16) |
                                   kPllcfgrSrcHse | (kPllQ << 24);
static_assert(kPllM >= 2u && kPllM <= 63u && kPllN >= 50u && kPllN <= 432u && kPllQ >= 2u &&
              kPllQ <= 15u && (kPllP == 2u || kPllP == 4u || kPllP == 6u || kPllP == 8u));

bool wait_set(std::uintptr_t address, std::uint32_t mask, std::uint32_t want, std::uint32_t polls) {
  for (std::uint32_t i = 0; i < polls; ++i) {
    if ((reg32(address) & mask) == want) return true;
  }
  return false;
}

}  // namespace

ClockStatus clock_init(std::uint32_t polls) {
  // 1. Start the crystal oscillator (no bypass: a crystal, not a clock input).
  reg32(kRccCr) = (reg32(kRccCr) & ~kCrHsebyp) | kCrHseon;
  if (!wait_set(kRccCr, kCrHserdy, kCrHserdy, polls)) return ClockStatus::HseTimeout;
  // 2. Voltage regulator scale 1, needed above 144 MHz (PWR clock on first).
  reg32(kRccApb1enr) |= kApb1enrPwren;
  const std::uint32_t settle = reg32(kRccApb1enr);  // the enable takes effect before the PWR access
  (void)settle;
  reg32(kPwrCr) |= kPwrCrVos;
  // 3. Flash wait states before raising the clock; read back (RM0090 3.5.1).
  reg32(kFlashAcr) = kFlashWaitStates | kAcrPrften | kAcrIcen | kAcrDcen;
  if ((reg32(kFlashAcr) & kAcrLatencyMask) != kFlashWaitStates) return ClockStatus::FlashLatency;
  // 4. Bus prescalers: AHB /1, APB1 /4 (42 MHz), APB2 /2 (84 MHz).
  std::uint32_t cfgr = reg32(kRccCfgr);
  cfgr &= ~((0xFu << kCfgrHpreShift) | (7u << kCfgrPpre1Shift) | (7u << kCfgrPpre2Shift));
  cfgr |= (0u << kCfgrHpreShift) | (ppre_bits(kApb1Div) << kCfgrPpre1Shift) |
          (ppre_bits(kApb2Div) << kCfgrPpre2Shift);
  reg32(kRccCfgr) = cfgr;
  // 5. Main PLL from HSE (written while the PLL is off), then lock.
  reg32(kRccCr) &= ~kCrPllon;
  if (!wait_set(kRccCr, kCrPllrdy, 0u, polls)) return ClockStatus::PllTimeout;
  reg32(kRccPllcfgr) = kPllcfgr;
  reg32(kRccCr) |= kCrPllon;
  if (!wait_set(kRccCr, kCrPllrdy, kCrPllrdy, polls)) return ClockStatus::PllTimeout;
  // 6. Switch SYSCLK to the PLL and wait for the switch status.
  reg32(kRccCfgr) = (reg32(kRccCfgr) & ~kCfgrSwMask) | kCfgrSwPll;
  if (!wait_set(kRccCfgr, kCfgrSwMask << kCfgrSwsShift, kCfgrSwPll << kCfgrSwsShift, polls)) {
    return ClockStatus::SwitchTimeout;
  }
  return ClockStatus::Ok;
}

std::uint32_t take_reset_flags() {
  const std::uint32_t csr = reg32(kRccCsr);
  reg32(kRccCsr) = csr | kCsrRmvf;
  return csr & 0xFE000000u;
}

}  // namespace betamu::hal::stm32f4
