// STM32F407 clock tree (RM0090 rev 19, chapter 7 "Reset and clock control"):
// SYSCLK 168 MHz from the main PLL fed by an 8 MHz HSE crystal, AHB 168 MHz,
// APB1 42 MHz (CAN1/2, IWDG bus), APB2 84 MHz, 48 MHz for USB/SDIO; flash at
// 5 wait states with prefetch and caches (RM0090 table 10, 2.7..3.6 V).
// The frequencies are the board's constants, checked here at compile time; the
// image computes CAN1's bit timing from kApb1Hz (firmware/ecu/stm32f4/main.cpp,
// the HAL's calculator over the bxCAN's limits).
#pragma once

#include <cstdint>

namespace betamu::hal::stm32f4 {

inline constexpr std::uint32_t kHseHz = 8000000u;  ///< board crystal
// PLL: f_VCO = HSE / M * N, SYSCLK = f_VCO / P, f_USB = f_VCO / Q.
inline constexpr std::uint32_t kPllM = 8;    ///< VCO input 1 MHz (1..2 MHz allowed)
inline constexpr std::uint32_t kPllN = 336;  ///< VCO 336 MHz (100..432 MHz allowed)
inline constexpr std::uint32_t kPllP = 2;    ///< SYSCLK 168 MHz
inline constexpr std::uint32_t kPllQ = 7;    ///< 48 MHz
inline constexpr std::uint32_t kVcoInHz = kHseHz / kPllM;
inline constexpr std::uint32_t kVcoHz = kVcoInHz * kPllN;
inline constexpr std::uint32_t kSysclkHz = kVcoHz / kPllP;
inline constexpr std::uint32_t kUsbHz = kVcoHz / kPllQ;
inline constexpr std::uint32_t kAhbDiv = 1;
inline constexpr std::uint32_t kApb1Div = 4;
inline constexpr std::uint32_t kApb2Div = 2;
inline constexpr std::uint32_t kHclkHz = kSysclkHz / kAhbDiv;
inline constexpr std::uint32_t kApb1Hz = kHclkHz / kApb1Div;  ///< 42 MHz: CAN1/2's clock
inline constexpr std::uint32_t kApb2Hz = kHclkHz / kApb2Div;
inline constexpr std::uint32_t kFlashWaitStates = 5;  ///< 150 < HCLK <= 168 MHz at 2.7..3.6 V

static_assert(kVcoInHz >= 1000000u && kVcoInHz <= 2000000u, "PLL input out of range");
static_assert(kVcoHz >= 100000000u && kVcoHz <= 432000000u, "VCO out of range");
static_assert(kSysclkHz == 168000000u, "SYSCLK must be 168 MHz");
static_assert(kUsbHz == 48000000u, "USB clock must be 48 MHz");
static_assert(kApb1Hz <= 42000000u && kApb2Hz <= 84000000u, "APB above its limit");
static_assert(kFlashWaitStates >= (kHclkHz - 1u) / 30000000u, "too few flash wait states");

/// Result of clock_init().
enum class ClockStatus : std::uint8_t {
  Ok = 0,          ///< running at kSysclkHz from the PLL
  HseTimeout,      ///< the crystal did not start: still on HSI 16 MHz
  PllTimeout,      ///< the PLL did not lock: still on HSI
  SwitchTimeout,   ///< SYSCLK did not switch to the PLL
  FlashLatency,    ///< the flash wait states did not take
};

/// Programs the clock tree (RM0090 7.2): HSE on, regulator scale 1, flash
/// wait states, bus prescalers, PLL configured and locked, SYSCLK switched.
/// Every wait is bounded (`polls`); on failure the core stays on HSI.
ClockStatus clock_init(std::uint32_t polls = 1000000u);

/// Reset cause flags of RCC_CSR as they were at reset; clears them (RMVF).
std::uint32_t take_reset_flags();
inline constexpr std::uint32_t kResetFlagIwdg = 1u << 29;   ///< IWDGRSTF
inline constexpr std::uint32_t kResetFlagSoft = 1u << 28;   ///< SFTRSTF
inline constexpr std::uint32_t kResetFlagPor = 1u << 27;    ///< PORRSTF
inline constexpr std::uint32_t kResetFlagPin = 1u << 26;    ///< PINRSTF

}  // namespace betamu::hal::stm32f4
