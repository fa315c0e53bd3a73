// What the bxCAN driver tests share: a settable HAL clock and the matrix's
// input identifiers (the production image's receive filters).
#pragma once

#include <cstddef>
#include <cstdint>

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

inline constexpr std::uint32_t kMatrixIds[] = {
    protocol::kIdImu,           protocol::kIdSteering,         protocol::kIdWheelSpeedFront,
    protocol::kIdWheelSpeedRear, protocol::kIdMotorCurrentFront, protocol::kIdMotorCurrentRear,
    protocol::kIdGroundSpeed};
inline constexpr std::size_t kMatrixCount = sizeof(kMatrixIds) / sizeof(kMatrixIds[0]);

}  // namespace betamu::test
