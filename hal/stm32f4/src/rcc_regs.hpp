// RCC register addresses (RM0090 7.3) used by the STM32F4 backend's sources
// (rcc.cpp: clock tree and reset flags; board.cpp: peripheral clocks and
// resets). Private to hal/stm32f4.
#pragma once

#include <cstdint>

namespace betamu::hal::stm32f4::rcc_regs {

inline constexpr std::uintptr_t kRcc = 0x40023800u;
inline constexpr std::uintptr_t kRccCr = kRcc + 0x00u;
inline constexpr std::uintptr_t kRccPllcfgr = kRcc + 0x04u;
inline constexpr std::uintptr_t kRccCfgr = kRcc + 0x08u;
inline constexpr std::uintptr_t kRccApb1rstr = kRcc + 0x20u;
inline constexpr std::uintptr_t kRccAhb1enr = kRcc + 0x30u;
inline constexpr std::uintptr_t kRccApb1enr = kRcc + 0x40u;
inline constexpr std::uintptr_t kRccCsr = kRcc + 0x74u;

}  // namespace betamu::hal::stm32f4::rcc_regs
