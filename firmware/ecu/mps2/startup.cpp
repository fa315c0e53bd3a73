// Cortex-M4F start-up for the betamu ECU image: vector table, reset handler
// (FPU on before any floating-point instruction, .data copied, .bss zeroed,
// stack painted, static constructors), fault handlers that report through
// semihosting and end the run with a failure instead of hanging.
#include <cstdint>

#include "betamu/hal/cortexm/reset.hpp"
#include "semihosting.hpp"
#include "startup.hpp"

extern "C" {
int main();
[[noreturn]] void Reset_Handler();
void Default_Handler();
void SysTick_Handler();
void HardFault_Handler();
}

namespace {

namespace cm = betamu::hal::cortexm;

[[noreturn]] void fault(const char* what) {
  betamu::ecu::semihost_write("FAULT: ");
  betamu::ecu::semihost_write(what);
  betamu::ecu::semihost_write("\n");
  betamu::ecu::semihost_exit(false);
}

}  // namespace

extern "C" void Default_Handler() { fault("unexpected exception"); }
// Images that run SysTick as an interrupt (the on-target replay) define their
// own; elsewhere it is polled and its interrupt is unexpected.
extern "C" __attribute__((weak)) void SysTick_Handler() { fault("unexpected SysTick interrupt"); }
extern "C" void HardFault_Handler() { fault("HardFault"); }
extern "C" void MemManage_Handler() { fault("MemManage"); }
extern "C" void BusFault_Handler() { fault("BusFault"); }
extern "C" void UsageFault_Handler() { fault("UsageFault"); }

// Runtime hooks a C++ image may reference (no libstdc++/libsupc++ linked).
extern "C" void __cxa_pure_virtual() { fault("pure virtual call"); }

extern "C" [[noreturn]] void Reset_Handler() {
  cm::enable_fpu();
  cm::init_data_and_bss();
  // Paint the unused stack below the current frame (a 256-byte margin) so
  // the peak depth can be measured later.
  cm::paint_stack(256u);
  cm::enable_fault_exceptions();
  cm::run_static_constructors();

  const int rc = main();
  betamu::ecu::semihost_exit(rc == 0);
}

namespace betamu::ecu {

std::uint32_t stack_size_bytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top__) -
                                    reinterpret_cast<std::uintptr_t>(&__stack_bottom__));
}

void stack_repaint() { cm::paint_stack(64u); }

std::uint32_t stack_peak_bytes() {
  const volatile std::uint32_t* p = &__stack_bottom__;
  while (p < &__stack_top__ && *p == cm::kStackPaint) {
    ++p;
  }
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(&__stack_top__) -
                                    reinterpret_cast<std::uintptr_t>(p));
}

}  // namespace betamu::ecu

// Cortex-M vector table: initial stack pointer, then the handlers. The
// AN386's external interrupts are unused and stay at Default_Handler.
using Handler = void (*)();
extern "C" __attribute__((section(".isr_vector"), used)) const Handler kVectorTable[16 + 32] = {
    reinterpret_cast<Handler>(&__stack_top__),
    Reset_Handler,
    Default_Handler,     // NMI
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    nullptr, nullptr, nullptr, nullptr,
    Default_Handler,     // SVCall
    Default_Handler,     // DebugMonitor
    nullptr,
    Default_Handler,     // PendSV
    SysTick_Handler,     // SysTick (weak: polled and never enabled, except in the replay image)
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler,
};
