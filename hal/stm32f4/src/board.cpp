#include "betamu/hal/stm32f4/board.hpp"

#include "betamu/hal/cortexm/mmio.hpp"
#include "rcc_regs.hpp"

namespace betamu::hal::stm32f4 {

namespace {

using cortexm::reg32;
using cortexm::reg8;
using namespace rcc_regs;

constexpr std::uint32_t kGpiobEn = 1u << 1;
constexpr std::uint32_t kCan1En = 1u << 25;
constexpr std::uintptr_t kGpiob = 0x40020400u;
constexpr std::uintptr_t kModer = kGpiob + 0x00u;
constexpr std::uintptr_t kOspeedr = kGpiob + 0x08u;
constexpr std::uintptr_t kPupdr = kGpiob + 0x0Cu;
constexpr std::uintptr_t kAfrh = kGpiob + 0x24u;
constexpr std::uintptr_t kNvicIser = 0xE000E100u;
constexpr std::uintptr_t kNvicIpr = 0xE000E400u;
constexpr std::uintptr_t kScbShpr3 = 0xE000ED20u;
constexpr std::uintptr_t kScbAircr = 0xE000ED0Cu;

void nvic_enable(std::uint32_t irq, std::uint8_t prio) {
  reg8(kNvicIpr + irq) = prio;
  reg32(kNvicIser + 4u * (irq / 32u)) = 1u << (irq % 32u);
}

}  // namespace

void can1_pins_and_clock() {
  reg32(kRccAhb1enr) |= kGpiobEn;
  reg32(kRccApb1enr) |= kCan1En;
  const std::uint32_t settle = reg32(kRccApb1enr);  // read back: enable done
  (void)settle;
  reg32(kRccApb1rstr) |= kCan1En;  // peripheral reset: registers at reset values
  reg32(kRccApb1rstr) &= ~kCan1En;
  // PB8 = CAN1_RX, PB9 = CAN1_TX: alternate function 9, high speed, pull-up on RX.
  reg32(kModer) = (reg32(kModer) & ~(0xFu << 16)) | (0xAu << 16);
  reg32(kOspeedr) = (reg32(kOspeedr) & ~(0xFu << 16)) | (0xAu << 16);
  reg32(kPupdr) = (reg32(kPupdr) & ~(0xFu << 16)) | (0x1u << 16);
  reg32(kAfrh) = (reg32(kAfrh) & ~0xFFu) | 0x99u;
}

void can1_enable_interrupts() {
  reg32(kScbShpr3) = (reg32(kScbShpr3) & 0x00FFFFFFu) | (static_cast<std::uint32_t>(kPrioSysTick) << 24);
  nvic_enable(kIrqCan1Rx0, kPrioCanRx);
  nvic_enable(kIrqCan1Rx1, kPrioCanRx);
  nvic_enable(kIrqCan1Sce, kPrioCanSce);
  nvic_enable(kIrqCan1Tx, kPrioCanTx);
}

void system_reset() {
  __asm__ volatile("dsb" ::: "memory");
  reg32(kScbAircr) = 0x05FA0004u;  // VECTKEY | SYSRESETREQ
  __asm__ volatile("dsb" ::: "memory");
  for (;;) {
  }
}

}  // namespace betamu::hal::stm32f4
