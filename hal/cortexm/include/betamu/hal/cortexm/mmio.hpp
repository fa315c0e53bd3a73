// Memory-mapped register access for the Cortex-M backends (hal/stm32f4, the
// ECU images' start-up code): a register is a volatile object at a fixed
// address. ECU builds only (the addresses exist on the target alone).
#pragma once

#include <cstdint>

namespace betamu::hal::cortexm {

/// The 32-bit register at `address`.
inline volatile std::uint32_t& reg32(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint32_t*>(address);
}

/// The 8-bit register at `address` (byte-addressable registers: NVIC_IPR).
inline volatile std::uint8_t& reg8(std::uintptr_t address) {
  return *reinterpret_cast<volatile std::uint8_t*>(address);
}

}  // namespace betamu::hal::cortexm
