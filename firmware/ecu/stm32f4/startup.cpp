// Start-up of the PRODUCTION image (STM32F407): vector table (16 core
// exceptions + 82 interrupts, RM0090 table 61), reset handler (FPU on before
// any floating-point instruction, .data copied, .bss zeroed, stack painted,
// fault exceptions enabled, static constructors, main), and fault handlers
// that leave a record (fault_record.hpp) and reset the chip. No semihosting.
#include <cstdint>

#include "betamu/hal/cortexm/reset.hpp"
#include "betamu/hal/stm32f4/board.hpp"
#include "fault_record.hpp"

extern "C" {
int main();
[[noreturn]] void Reset_Handler();
void betamu_fault_entry(const std::uint32_t* frame, std::uint32_t exc_return);
void Fault_Handler();
void SysTick_Handler();
void CAN1_TX_IRQHandler();
void CAN1_RX0_IRQHandler();
void CAN1_RX1_IRQHandler();
void CAN1_SCE_IRQHandler();
}

namespace {

namespace cm = betamu::hal::cortexm;
using cm::reg32;

}  // namespace

namespace betamu::ecu {

__attribute__((section(".noinit"))) FaultRecord betamu_fault_record;

bool fault_record_start(std::uint32_t reset_flags) {
  FaultRecord& r = betamu_fault_record;
  const bool had_fault = r.magic == kFaultMagic && r.count > 0u;
  if (r.magic != kFaultMagic) {
    r = FaultRecord{};
    r.magic = kFaultMagic;
  }
  r.reset_flags = reset_flags;
  return had_fault;
}

}  // namespace betamu::ecu

// Every fault and every unexpected interrupt: find the stacked frame (MSP or
// PSP by EXC_RETURN bit 2) and record it.
extern "C" __attribute__((naked)) void Fault_Handler() {
  __asm__ volatile(
      "tst lr, #4\n\t"
      "ite eq\n\t"
      "mrseq r0, msp\n\t"
      "mrsne r0, psp\n\t"
      "mov r1, lr\n\t"
      "b betamu_fault_entry\n\t");
}

extern "C" void betamu_fault_entry(const std::uint32_t* frame, std::uint32_t exc_return) {
  betamu::ecu::FaultRecord& r = betamu::ecu::betamu_fault_record;
  if (r.magic != betamu::ecu::kFaultMagic) {
    r = betamu::ecu::FaultRecord{};
    r.magic = betamu::ecu::kFaultMagic;
  }
  std::uint32_t ipsr = 0;
  __asm__ volatile("mrs %0, ipsr" : "=r"(ipsr));
  r.count = r.count + 1u;
  r.ipsr = ipsr & 0x1FFu;
  // The frame may be unreadable (stacking fault): only read it when it lies
  // in SRAM or CCM.
  const auto a = reinterpret_cast<std::uintptr_t>(frame);
  const bool readable = (a >= 0x20000000u && a + 32u <= 0x20020000u) ||
                        (a >= 0x10000000u && a + 32u <= 0x10010000u);
  r.lr = readable ? frame[5] : 0u;
  r.pc = readable ? frame[6] : 0u;
  r.xpsr = readable ? frame[7] : 0u;
  r.cfsr = reg32(0xE000ED28u);
  r.hfsr = reg32(0xE000ED2Cu);
  r.mmfar = reg32(0xE000ED34u);
  r.bfar = reg32(0xE000ED38u);
  r.exc_return = exc_return;
  betamu::hal::stm32f4::system_reset();
}

// Runtime hook a C++ image may reference (no libsupc++ linked).
extern "C" void __cxa_pure_virtual() { Fault_Handler(); }

extern "C" [[noreturn]] void Reset_Handler() {
  cm::enable_fpu();
  cm::init_data_and_bss();
  // Stack paint below the current frame (256-byte margin), for a debugger's
  // or a test's high-water mark.
  cm::paint_stack(256u);
  // MemManage, BusFault, UsageFault get their own exception (recorded with
  // their number); divide by zero traps (CCR.DIV_0_TRP).
  cm::enable_fault_exceptions();
  reg32(0xE000ED14u) |= (1u << 4);  // CCR.DIV_0_TRP
  cm::run_static_constructors();
  (void)main();
  betamu::hal::stm32f4::system_reset();  // main never returns
}

using Handler = void (*)();
constexpr std::uint32_t kVectors = 16u + betamu::hal::stm32f4::kIrqCount;

// Core exceptions, then the STM32F407's 82 interrupts (RM0090 table 61):
// only SysTick and CAN1 are used; every other entry records a fault.
extern "C" __attribute__((section(".isr_vector"), used)) const Handler kVectorTable[kVectors] = {
    reinterpret_cast<Handler>(&__stack_top__),
    Reset_Handler,
    Fault_Handler,  // NMI
    Fault_Handler,  // HardFault
    Fault_Handler,  // MemManage
    Fault_Handler,  // BusFault
    Fault_Handler,  // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Fault_Handler,  // SVCall
    Fault_Handler,  // DebugMonitor
    nullptr,
    Fault_Handler,  // PendSV
    SysTick_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler,
    CAN1_TX_IRQHandler,  // IRQ 19
    CAN1_RX0_IRQHandler,  // IRQ 20
    CAN1_RX1_IRQHandler,  // IRQ 21
    CAN1_SCE_IRQHandler,  // IRQ 22
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
};
