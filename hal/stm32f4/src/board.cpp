#include "betamu/hal/stm32f4/board.hpp"

namespace betamu::hal::stm32f4 {

namespace {

volatile std::uint32_t& reg(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}
volatile std::uint8_t& reg8(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint8_t*>(address);
}

constexpr std::uintptr_t kRcc = 0x40023800u;
constexpr std::uintptr_t kRccAhb1enr = kRcc + 0x30u;
constexpr std::uintptr_t kRccApb1rstr = kRcc + 0x20u;
constexpr std::uintptr_t kRccApb1enr = kRcc + 0x40u;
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
  reg(kNvicIser + 4u * (irq / 32u)) = 1u << (irq % 32u);
}

}  // namespace

void can1_pins_and_clock() {
  reg(kRccAhb1enr) |= kGpiobEn;
  reg(kRccApb1enr) |= kCan1En;
  const std::uint32_t settle = reg(kRccApb1enr);  // read back: enable done
  (void)settle;
  reg(kRccApb1rstr) |= kCan1En;  // peripheral reset: registers at reset values
  reg(kRccApb1rstr) &= ~kCan1En;
  // PB8 = CAN1_RX, PB9 = CAN1_TX: alternate function 9, high speed, pull-up on RX.
  reg(kModer) = (reg(kModer) & ~(0xFu << 16)) | (0xAu << 16);
  reg(kOspeedr) = (reg(kOspeedr) & ~(0xFu << 16)) | (0xAu << 16);
  reg(kPupdr) = (reg(kPupdr) & ~(0xFu << 16)) | (0x1u << 16);
  reg(kAfrh) = (reg(kAfrh) & ~0xFFu) | 0x99u;
}

void can1_enable_interrupts() {
  reg(kScbShpr3) = (reg(kScbShpr3) & 0x00FFFFFFu) | (static_cast<std::uint32_t>(kPrioSysTick) << 24);
  nvic_enable(kIrqCan1Rx0, kPrioCanRx);
  nvic_enable(kIrqCan1Rx1, kPrioCanRx);
  nvic_enable(kIrqCan1Sce, kPrioCanSce);
}

void system_reset() {
  __asm__ volatile("dsb" ::: "memory");
  reg(kScbAircr) = 0x05FA0004u;  // VECTKEY | SYSRESETREQ
  __asm__ volatile("dsb" ::: "memory");
  for (;;) {
  }
}

}  // namespace betamu::hal::stm32f4
