// STM32F4 independent watchdog (RM0090 chapter 21), clocked by the ~32 kHz
// LSI: once started it cannot be stopped; kick() must come within the
// timeout or the chip resets (RCC_CSR.IWDGRSTF tells afterwards).
#pragma once

#include <cstdint>

namespace betamu::hal::stm32f4 {

inline constexpr std::uint32_t kLsiHz = 32000u;  ///< nominal (17..47 kHz over temperature)

struct IwdgSetting {
  std::uint32_t pr = 0;   ///< IWDG_PR: divider 4 << pr
  std::uint32_t rlr = 0;  ///< IWDG_RLR: 0..4095
};

/// Prescaler and reload for a nominal timeout (ms); the smallest divider
/// that fits, so the resolution is the finest.
constexpr IwdgSetting iwdg_setting(std::uint32_t timeout_ms) {
  for (std::uint32_t pr = 0; pr <= 6u; ++pr) {
    const std::uint32_t div = 4u << pr;
    const std::uint64_t counts = static_cast<std::uint64_t>(kLsiHz) * timeout_ms / (1000u * div);
    if (counts >= 1u && counts <= 4096u) return IwdgSetting{pr, static_cast<std::uint32_t>(counts - 1u)};
  }
  return IwdgSetting{6u, 4095u};
}

/// Starts the watchdog with the timeout; false when the prescaler/reload
/// update did not complete (SR.PVU/RVU stuck) within `polls`.
bool iwdg_start(std::uint32_t timeout_ms, std::uint32_t polls = 100000u);
/// Reloads the counter (KR = 0xAAAA).
void iwdg_kick();

}  // namespace betamu::hal::stm32f4
