// STM32F407 board wiring of the ECU: CAN1 on PB8 (RX) / PB9 (TX), AF9;
// CAN1 interrupt numbers and NVIC priorities.
#pragma once

#include <cstdint>

namespace betamu::hal::stm32f4 {

inline constexpr std::uint32_t kIrqCan1Tx = 19;
inline constexpr std::uint32_t kIrqCan1Rx0 = 20;
inline constexpr std::uint32_t kIrqCan1Rx1 = 21;
inline constexpr std::uint32_t kIrqCan1Sce = 22;
inline constexpr std::uint32_t kIrqCount = 82;  ///< STM32F407 external interrupts

/// NVIC priorities (4 bits implemented; lower is more urgent): CAN receive
/// above SysTick, so frames are stamped and moved out of the 3-deep FIFOs
/// while the control task runs; CAN transmit-complete (moves the driver's
/// queued frames into the freed mailboxes) with the error interrupt, above
/// SysTick, so a frame queued behind the three mailboxes goes out within a
/// frame's bus time even while the control step runs. TX and SCE share one
/// level: they never preempt each other.
inline constexpr std::uint8_t kPrioCanRx = 0x40;
inline constexpr std::uint8_t kPrioCanSce = 0x60;
inline constexpr std::uint8_t kPrioCanTx = 0x60;
inline constexpr std::uint8_t kPrioSysTick = 0x80;

/// Clocks GPIOB and CAN1 (RCC AHB1ENR/APB1ENR), resets CAN1, puts PB8/PB9 in
/// alternate function 9 (CAN1) with pull-up on RX.
void can1_pins_and_clock();
/// Priorities and enables CAN1_TX, CAN1_RX0, CAN1_RX1, CAN1_SCE in the NVIC; SysTick
/// priority in SCB_SHPR3.
void can1_enable_interrupts();
/// Software reset (SCB_AIRCR SYSRESETREQ).
[[noreturn]] void system_reset();

}  // namespace betamu::hal::stm32f4
