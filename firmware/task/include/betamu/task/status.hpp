// The status decision of the control task: which of the CAN matrix's
// conditions are active this tick, and what they mean for Degraded, BetaValid
// and FaultCode (docs/can-matrix.md, the status table). Pure logic,
// no I/O, no heap; usable on the ECU.
#pragma once

#include <cstdint>

namespace betamu::task {

/// FaultCode values of OBSERVER_STATE (can-matrix.md). The smallest active one
/// is published.
enum class FaultCode : std::uint8_t {
  None = 0,
  ImuMissing = 1,          ///< yaw rate or lateral acceleration missing (> 100 ms or Valid 0)
  SteeringMissing = 2,     ///< steering-wheel angle missing
  NoSpeedSource = 3,       ///< expected GROUND_SPEED and every wheel speed missing
  WheelOrMotorMissing = 4, ///< an expected wheel speed or motor current missing
  FrameRejected = 5,       ///< an expected input frame rejected (CRC, counter, DLC) in the last 100 ms
  NumericGuard = 6,        ///< the estimator (or the task) had to clamp a state or output
  Overrun = 7,             ///< a control-task overrun in the last 100 ms
  GroundSpeedMissing = 8,  ///< expected GROUND_SPEED missing, speed taken from the wheels
  CanFault = 9,            ///< CAN bus-off now, or a transmit failure in the last 100 ms
  // An input that passes every frame check but contradicts physics or the
  // other sensors is excluded (docs/plausibility.md): it counts as missing
  // for BetaValid and MuIdentified and raises its own code instead of 1..4
  // (or 8). By the smallest-number rule these rank after 1..9.
  YawRateImplausible = 10,      ///< yaw rate excluded
  LatAccelImplausible = 11,     ///< lateral acceleration excluded
  LongAccelImplausible = 12,    ///< longitudinal acceleration excluded
  SteeringImplausible = 13,     ///< steering angle excluded
  WheelSpeedImplausible = 14,   ///< one or more wheel speeds excluded
  GroundSpeedImplausible = 15,  ///< GROUND_SPEED excluded
};

/// Bits of StatusConditions::implausible: the estimator's excluded inputs
/// (core::ExcludedInput, betamu/core/plausibility.hpp, same values).
inline constexpr std::uint16_t kImplYawRate = 1u << 0;
inline constexpr std::uint16_t kImplLatAccel = 1u << 1;
inline constexpr std::uint16_t kImplLongAccel = 1u << 2;
inline constexpr std::uint16_t kImplSteering = 1u << 3;
inline constexpr std::uint16_t kImplWheels = 0xFu << 4;  ///< any of the four wheel speeds
inline constexpr std::uint16_t kImplGroundSpeed = 1u << 8;

/// The conditions of one tick. "expected" inputs only: an input the vehicle
/// does not have (inputs.* false) never sets any of these.
struct StatusConditions {
  bool imu_stale = false;           ///< IMU frame: no accepted frame for > 30 ms
  bool imu_missing = false;         ///< yaw rate or lat. accel missing (> 100 ms, never, or Valid 0)
  bool long_accel_missing = false;  ///< LongAccel missing (> 100 ms, never, or Valid 0)
  bool steering_stale = false;      ///< STEERING frame stale (> 30 ms)
  bool steering_missing = false;    ///< steering-wheel angle missing
  bool wheel_speed_stale = false;   ///< an expected wheel-speed frame stale
  bool wheel_speed_missing = false; ///< an expected wheel-speed signal missing
  bool any_wheel_speed = false;     ///< at least one expected wheel speed is usable
  bool motor_current_stale = false; ///< an expected motor-current frame stale
  bool motor_current_missing = false;  ///< an expected motor-current signal missing
  bool ground_speed_expected = false;  ///< inputs.ground_speed
  bool ground_speed_stale = false;  ///< expected GROUND_SPEED frame stale
  bool ground_speed_missing = false;   ///< expected GROUND_SPEED signal missing
  bool frame_rejected = false;      ///< an expected input frame rejected in the last 100 ms
  bool numeric_guard = false;       ///< FaultCode 6 condition
  bool overrun = false;             ///< FaultCode 7 condition
  bool can_fault = false;           ///< FaultCode 9 condition
  std::uint16_t implausible = 0;    ///< inputs excluded as implausible (kImpl* bits; codes 10..15)
  bool any_wheel_plausible = true;  ///< some usable expected wheel speed is not excluded
};

/// What the conditions decide.
struct StatusDecision {
  bool degraded = false;          ///< Degraded bit of BETA_MU
  bool beta_inputs_ok = false;    ///< IMU, steering and a speed source usable (BetaValid may be 1)
  bool no_speed_source = false;   ///< FaultCode 3 condition
  FaultCode fault_code = FaultCode::None;  ///< smallest active code
  std::uint16_t active_codes = 0; ///< bit n set when code n is active (n = 1..15)
};

/// The status table of can-matrix.md. The control task decides once per
/// tick, after the estimator's step (whose exclusions and numeric guard are
/// conditions).
StatusDecision decide_status(const StatusConditions& c);

/// FaultCode 3's condition: the expected GROUND_SPEED (if the vehicle has it)
/// and every expected wheel speed are missing.
bool no_speed_source(const StatusConditions& c);

/// The beta inputs are present: IMU, steering and a speed source usable,
/// the plausibility exclusions not counted (decide_status's beta_inputs_ok
/// before the estimator has run). The control task's re-initialisation rule
/// and the shadow estimator's BetaValid use it.
bool beta_inputs_present(const StatusConditions& c);

}  // namespace betamu::task
