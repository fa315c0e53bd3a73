// The fault record of the production image: written by the fault handlers
// (HardFault, MemManage, BusFault, UsageFault, unexpected interrupts) into a
// NOLOAD section in SRAM that the start-up code does not clear, followed
// by a system reset. After the reset the record is still there: a debugger
// reads the symbol betamu_fault_record, and the firmware keeps it (count
// grows with each fault) until power is lost.
#pragma once

#include <cstdint>

namespace betamu::ecu {

inline constexpr std::uint32_t kFaultMagic = 0xFA017EC0u;

struct FaultRecord {
  std::uint32_t magic;        ///< kFaultMagic when the record is valid
  std::uint32_t count;        ///< faults since power-on
  std::uint32_t ipsr;         ///< exception number (3 HardFault, 4 MemManage, 5 BusFault, 6 UsageFault, 16+ IRQ)
  std::uint32_t pc;           ///< stacked PC: the faulting instruction
  std::uint32_t lr;           ///< stacked LR
  std::uint32_t xpsr;         ///< stacked xPSR
  std::uint32_t cfsr;         ///< SCB CFSR (0xE000ED28): MMFSR | BFSR | UFSR
  std::uint32_t hfsr;         ///< SCB HFSR (0xE000ED2C)
  std::uint32_t mmfar;        ///< SCB MMFAR (0xE000ED34)
  std::uint32_t bfar;         ///< SCB BFAR (0xE000ED38)
  std::uint32_t exc_return;   ///< LR at exception entry (which stack, FPU frame)
  std::uint32_t reset_flags;  ///< RCC_CSR reset flags seen at the last start
  std::uint32_t clock_status; ///< hal::stm32f4::ClockStatus of the last start (0 ok)
};

/// The record (in .noinit). Valid when magic == kFaultMagic.
extern "C" FaultRecord betamu_fault_record;

/// At start-up: makes the record valid if it is not (count 0) and stores the
/// reset flags; returns whether it held a fault from before the reset.
bool fault_record_start(std::uint32_t reset_flags);

}  // namespace betamu::ecu
