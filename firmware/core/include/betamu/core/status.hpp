// The estimator's status flags as one word (EstimatorOutputs::status): a
// union of a 32-bit value and its bit-field flags, whose low byte is laid out
// as the published status bits (docs/can-protocol.md, "Frames betamu sends"):
//
//   bits 0..3  BETA_MU byte 6 bits 4..7         BetaValid, MuIdentified, (Degraded), TireSaturation
//   bits 4..7  FRICTION_DETAIL byte 6 bits 4..7 LowerBoundValid, MuFromLongitudinal,
//                                               MuFromLateral, MuHeld
//   bits 8..   the estimator's own flags, published by no frame
//
// so the control task hands a frame its nibble (kBetaMuShift,
// kFrictionDetailShift) and the codec copies the bits. Degraded (bit 2) is
// the control task's decision (task::StatusDecision): the estimator leaves
// it 0. Test test_status (tests/firmware/core) holds each flag to its bit,
// test_control_task each published one to the frame's bit, and
// test_dbc_agreement the frame's bits to the DBC's.
#pragma once

#include <cstdint>

namespace betamu::core {

union EstimatorStatus {
  struct Flags {
    bool beta_valid : 1;            ///< bit 0: BetaValid
    bool mu_identified : 1;         ///< bit 1: MuIdentified
    bool : 1;                       ///< bit 2: Degraded, the control task's (always 0 here)
    bool tire_saturation : 1;       ///< bit 3: TireSaturation
    bool lower_bound_valid : 1;     ///< bit 4: LowerBoundValid: the vehicle has moved
    bool mu_from_longitudinal : 1;  ///< bit 5: MuFromLongitudinal: slip evidence contributed this period
    bool mu_from_lateral : 1;       ///< bit 6: MuFromLateral: axle-force evidence contributed this period
    bool mu_held : 1;               ///< bit 7: MuHeld: identified, but no source contributed this period
    bool numeric_guard : 1;         ///< bit 8: a state or output had to be clamped (FaultCode 6)
    bool speed_valid : 1;           ///< bit 9: a usable speed source exists
    bool speed_from_ground : 1;     ///< bit 10: speed came from GROUND_SPEED
  } flags;
  std::uint32_t value = 0;  ///< every flag 0; the flags' bits, the rest always 0
};
static_assert(sizeof(EstimatorStatus) == sizeof(std::uint32_t), "the status is one 32-bit word");

/// Where each frame's four status bits (byte 6 bits 4..7) sit in EstimatorStatus::value.
inline constexpr unsigned kBetaMuShift = 0;          ///< BETA_MU's
inline constexpr unsigned kFrictionDetailShift = 4;  ///< FRICTION_DETAIL's
inline constexpr std::uint32_t kFrameStatusMask = 0x0Fu;  ///< four bits per frame

/// The four status bits of one frame (shift: kBetaMuShift or kFrictionDetailShift), bit 0 first.
constexpr std::uint8_t frame_status_bits(std::uint32_t value, unsigned shift) {
  return static_cast<std::uint8_t>((value >> shift) & kFrameStatusMask);
}

}  // namespace betamu::core
