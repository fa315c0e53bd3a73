// The steps of a Cortex-M4F reset handler that every betamu image shares
// (firmware/ecu/mps2/startup.cpp for the QEMU mps2-an386 images,
// firmware/ecu/stm32f4/startup.cpp for the production STM32F407), on the
// linker-script symbols both scripts define. Each step is force-inlined into
// the reset handler: it runs before .data exists and before the FPU is on,
// and the stack paint starts from the handler's own stack pointer. ECU builds
// only.
#pragma once

#include <cstdint>

#include "betamu/hal/cortexm/mmio.hpp"

extern "C" {
// Linker script symbols (mps2_an386.ld, stm32f407.ld).
extern std::uint32_t __data_load__;
extern std::uint32_t __data_start__;
extern std::uint32_t __data_end__;
extern std::uint32_t __bss_start__;
extern std::uint32_t __bss_end__;
extern std::uint32_t __stack_bottom__;
extern std::uint32_t __stack_top__;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
}

namespace betamu::hal::cortexm {

/// The word the unused stack is painted with (high-water mark).
inline constexpr std::uint32_t kStackPaint = 0xDEADBEEFu;

inline constexpr std::uintptr_t kScbCpacr = 0xE000ED88u;  ///< coprocessor access control
inline constexpr std::uintptr_t kScbShcsr = 0xE000ED24u;  ///< system handler control and state

/// CPACR: CP10 and CP11 full access, then barriers: before any VFP instruction.
[[gnu::always_inline]] inline void enable_fpu() {
  reg32(kScbCpacr) |= (0xFu << 20);
  __asm__ volatile("dsb\n\tisb" ::: "memory");
}

/// .data copied from its load address, .bss zeroed. Volatile accesses keep
/// the compiler from turning these loops into library calls that might run
/// before the FPU is on or before .data exists.
[[gnu::always_inline]] inline void init_data_and_bss() {
  volatile std::uint32_t* src = &__data_load__;
  for (volatile std::uint32_t* dst = &__data_start__; dst < &__data_end__;) {
    *dst++ = *src++;
  }
  for (volatile std::uint32_t* dst = &__bss_start__; dst < &__bss_end__;) {
    *dst++ = 0u;
  }
}

/// Paints the stack from its bottom up to margin_bytes below the caller's
/// stack pointer with kStackPaint.
[[gnu::always_inline]] inline void paint_stack(std::uint32_t margin_bytes) {
  std::uint32_t sp = 0;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (volatile std::uint32_t* p = &__stack_bottom__;
       reinterpret_cast<std::uint32_t>(p) < sp - margin_bytes;) {
    *p++ = kStackPaint;
  }
}

/// Bus, memory-management and usage faults get their own exceptions (SHCSR).
inline void enable_fault_exceptions() {
  reg32(kScbShcsr) |= (1u << 16) | (1u << 17) | (1u << 18);
}

/// The static constructors (.init_array), in order.
inline void run_static_constructors() {
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) {
    (*f)();
  }
}

}  // namespace betamu::hal::cortexm
