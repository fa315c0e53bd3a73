// What the bxCAN driver tests share: a settable HAL clock and the matrix's
// input identifiers (the production image's receive filters), the driver
// configuration of the production board (500 kbit/s from APB1 42 MHz).
#pragma once

#include <cstddef>
#include <cstdint>

#include "betamu/drivers/bxcan.hpp"
#include "betamu/hal/clock.hpp"
#include "betamu/protocol/can_matrix.hpp"

namespace betamu::test {

/// A HAL clock the test sets by hand.
class FakeClock final : public hal::Clock {
 public:
  explicit FakeClock(std::uint64_t start_us) : now(start_us) {}
  std::uint64_t now;  ///< the time now_us() returns, us
  std::uint64_t now_us() const override { return now; }
};

/// The production board's CAN clock (APB1 of the STM32F407 at 168 MHz), Hz.
inline constexpr std::uint32_t kApb1Hz = 42000000u;
/// Its 500 kbit/s timing, the one the production image uses.
inline constexpr drivers::bxcan::BitTiming kTiming500k =
    drivers::bxcan::compute_bit_timing(kApb1Hz, 500000u);
/// The driver configured as on the production board.
constexpr drivers::bxcan::Config board_config() {
  drivers::bxcan::Config c;
  c.timing = kTiming500k;
  return c;
}

inline constexpr std::uint32_t kMatrixIds[] = {
    protocol::kIdImu,           protocol::kIdSteering,         protocol::kIdWheelSpeedFront,
    protocol::kIdWheelSpeedRear, protocol::kIdMotorCurrentFront, protocol::kIdMotorCurrentRear,
    protocol::kIdGroundSpeed};
inline constexpr std::size_t kMatrixCount = sizeof(kMatrixIds) / sizeof(kMatrixIds[0]);

}  // namespace betamu::test
