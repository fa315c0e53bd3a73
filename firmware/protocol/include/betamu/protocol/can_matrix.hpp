// betamu CAN matrix, version 1.2 (docs/can-protocol.md, config/can/betamu.dbc):
// frame identifiers, signals in physical units, pack and unpack, CRC-8/SAE-J1850
// and the alive counter. Allocation-free; usable on the ECU.
//
// Encoding rule: physical / scale is rounded to the nearest raw value (halves
// away from zero) and saturated at the raw type's limits. NaN encodes as raw 0
// (and the caller is expected to clear the signal's Valid bit); +Inf and -Inf
// saturate to the raw maximum and minimum.
#pragma once

#include <cstdint>

#include "betamu/hal/can_frame.hpp"

namespace betamu::protocol {

using hal::CanFrame;

// Identifiers (11-bit).
inline constexpr std::uint32_t kIdImu = 0x100;
inline constexpr std::uint32_t kIdSteering = 0x101;
inline constexpr std::uint32_t kIdWheelSpeedFront = 0x110;
inline constexpr std::uint32_t kIdWheelSpeedRear = 0x111;
inline constexpr std::uint32_t kIdMotorCurrentFront = 0x120;
inline constexpr std::uint32_t kIdMotorCurrentRear = 0x121;
inline constexpr std::uint32_t kIdGroundSpeed = 0x130;
inline constexpr std::uint32_t kIdBetaMu = 0x200;
inline constexpr std::uint32_t kIdObserverState = 0x201;
inline constexpr std::uint32_t kIdBetamuInfo = 0x202;
inline constexpr std::uint32_t kIdFrictionDetail = 0x203;

inline constexpr std::uint8_t kDlc = 8;          ///< every frame of the matrix
inline constexpr std::uint64_t kSendPeriodUs = 10000;  ///< input frames' period, us

// Scales (physical = raw * scale).
inline constexpr float kScaleYawRate = 0.0001f;       ///< rad/s per bit
inline constexpr float kScaleAccel = 0.001f;          ///< m/s^2 per bit
inline constexpr float kScaleSteerAngle = 0.001f;     ///< rad per bit
inline constexpr float kScaleSteerRate = 0.01f;       ///< rad/s per bit
inline constexpr float kScaleWheelSpeed = 0.01f;      ///< rad/s per bit
inline constexpr float kScaleMotorCurrent = 0.02f;    ///< A per bit
inline constexpr float kScaleLongSpeed = 0.01f;       ///< m/s per bit
inline constexpr float kScaleSlipAngle = 0.0001f;     ///< rad per bit
inline constexpr float kScaleFriction = 0.001f;       ///< 1 per bit
inline constexpr float kScaleVehicleSpeed = 0.01f;    ///< m/s per bit
inline constexpr float kScaleMuLowerBound = 0.001f;   ///< 1 per bit
inline constexpr float kScaleMuUncertainty = 0.001f;  ///< 1 per bit
inline constexpr float kScaleCorneringScale = 0.001f; ///< 1 per bit

/// 0x100 IMU.
struct ImuSignals {
  float yaw_rate_radps = 0.0f;   ///< YawRate, rad/s, + left turn
  float lat_accel_mps2 = 0.0f;   ///< LatAccel, m/s^2, + left
  float long_accel_mps2 = 0.0f;  ///< LongAccel, m/s^2, + forward
  bool yaw_rate_valid = false;
  bool lat_accel_valid = false;
  bool long_accel_valid = false;
};

/// 0x101 STEERING.
struct SteeringSignals {
  float angle_rad = 0.0f;  ///< SteeringWheelAngle, rad, + left
  float rate_radps = 0.0f; ///< SteeringWheelRate, rad/s
  bool angle_valid = false;
};

/// 0x110 WHEEL_SPEED_FRONT and 0x111 WHEEL_SPEED_REAR.
struct WheelSpeedSignals {
  float left_radps = 0.0f;   ///< FL or RL, rad/s, + rolling forward
  float right_radps = 0.0f;  ///< FR or RR, rad/s
  bool left_valid = false;
  bool right_valid = false;
};

/// 0x120 MOTOR_CURRENT_FRONT and 0x121 MOTOR_CURRENT_REAR.
struct MotorCurrentSignals {
  float left_a = 0.0f;   ///< FL or RL q-axis current, A, + driving forward
  float right_a = 0.0f;  ///< FR or RR, A
  bool left_valid = false;
  bool right_valid = false;
};

/// 0x130 GROUND_SPEED.
struct GroundSpeedSignals {
  float long_speed_mps = 0.0f;  ///< LongSpeed, m/s
  bool valid = false;
};

/// BETA_MU's four status bits (byte 6 bits 4..7) as one word: value bit n is
/// byte 6 bit 4 + n, so pack and unpack copy the bits. The estimator's status
/// word (core::EstimatorStatus) has the same bits at kBetaMuShift.
union BetaMuStatus {
  struct Flags {
    bool beta_valid : 1;       ///< bit 0: BetaValid (byte 6 bit 4)
    bool mu_identified : 1;    ///< bit 1: MuIdentified (byte 6 bit 5)
    bool degraded : 1;         ///< bit 2: Degraded (byte 6 bit 6)
    bool tire_saturation : 1;  ///< bit 3: TireSaturation (byte 6 bit 7)
  } flags;
  std::uint8_t value = 0;  ///< the four bits, bit 0 first; bits 4..7 always 0
};

/// FRICTION_DETAIL's four status bits (byte 6 bits 4..7) as one word, as
/// BetaMuStatus (core::EstimatorStatus has them at kFrictionDetailShift).
union FrictionDetailStatus {
  struct Flags {
    bool lower_bound_valid : 1;     ///< bit 0: LowerBoundValid (byte 6 bit 4)
    bool mu_from_longitudinal : 1;  ///< bit 1: MuFromLongitudinal (byte 6 bit 5)
    bool mu_from_lateral : 1;       ///< bit 2: MuFromLateral (byte 6 bit 6)
    bool mu_held : 1;               ///< bit 3: MuHeld (byte 6 bit 7)
  } flags;
  std::uint8_t value = 0;  ///< the four bits, bit 0 first; bits 4..7 always 0
};

/// 0x200 BETA_MU.
struct BetaMuSignals {
  float body_slip_angle_rad = 0.0f;  ///< BodySlipAngle, rad, + left
  float road_friction = 0.0f;        ///< RoadFriction, 1 (uint16)
  float vehicle_speed_mps = 0.0f;    ///< VehicleSpeed, m/s, negative when reversing
  BetaMuStatus status{};             ///< BetaValid, MuIdentified, Degraded, TireSaturation
};

/// 0x201 OBSERVER_STATE.
struct ObserverStateSignals {
  float yaw_rate_estimate_radps = 0.0f;  ///< YawRateEstimate, rad/s
  float front_slip_angle_rad = 0.0f;     ///< FrontSlipAngle, rad
  float rear_slip_angle_rad = 0.0f;      ///< RearSlipAngle, rad
  std::uint8_t fault_code = 0;           ///< FaultCode, 0..15
};

/// 0x203 FRICTION_DETAIL (every period, after OBSERVER_STATE).
struct FrictionDetailSignals {
  float mu_lower_bound = 0.0f;    ///< MuLowerBound: demonstrated friction, 1 (uint16)
  float mu_uncertainty = 0.0f;    ///< MuUncertainty: one standard deviation of RoadFriction, 1 (uint16)
  float cornering_scale = 0.0f;   ///< CorneringScale: identified factor on the cornering stiffnesses, 1 (uint16)
  FrictionDetailStatus status{};  ///< LowerBoundValid, MuFromLongitudinal, MuFromLateral, MuHeld
};

/// 0x202 BETAMU_INFO (optional identity frame, once a second).
struct BetamuInfoSignals {
  std::uint8_t version_major = 0;
  std::uint8_t version_minor = 0;
  std::uint8_t version_patch = 0;
  std::uint32_t config_hash24 = 0;  ///< low 24 bits of the configuration hash
};

/// CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, no reflection, xorout 0xFF) of len bytes.
std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::uint32_t len);

/// The matrix's frame CRC: over the ID low byte, the ID high byte, then bytes 0..6.
std::uint8_t frame_crc(std::uint32_t id, const std::uint8_t* data8);

/// Next alive counter value: (counter + 1) mod 16.
constexpr std::uint8_t next_counter(std::uint8_t counter) {
  return static_cast<std::uint8_t>((counter + 1u) & 0x0Fu);
}

/// Raw-value helpers (the encoding rule above). Exposed for tests.
std::int16_t encode_int16(float physical, float scale);
std::uint16_t encode_uint16(float physical, float scale);

// Pack: fills id, len = 8, data including counter (low nibble of byte 6, taken
// mod 16), status bits and CRC. Unpack: decodes the signals of a frame of the
// right id; returns false (and leaves out untouched) when id or len is wrong
// (and for extended, remote or FD frames, which are never frames of the matrix).
// Unpack does not check CRC or counter: that is RxCheckTable's job.
// pack_wheel_speed and pack_motor_current with an id that is not one of their
// two identifiers produce a frame with len 0 (which every receiver rejects).
// FaultCode values above 15 saturate to 15.
void pack_imu(const ImuSignals& s, std::uint8_t counter, CanFrame& out);
void pack_steering(const SteeringSignals& s, std::uint8_t counter, CanFrame& out);
void pack_wheel_speed(std::uint32_t id, const WheelSpeedSignals& s, std::uint8_t counter,
                      CanFrame& out);
void pack_motor_current(std::uint32_t id, const MotorCurrentSignals& s, std::uint8_t counter,
                        CanFrame& out);
void pack_ground_speed(const GroundSpeedSignals& s, std::uint8_t counter, CanFrame& out);
void pack_beta_mu(const BetaMuSignals& s, std::uint8_t counter, CanFrame& out);
void pack_observer_state(const ObserverStateSignals& s, std::uint8_t counter, CanFrame& out);
void pack_betamu_info(const BetamuInfoSignals& s, std::uint8_t counter, CanFrame& out);
void pack_friction_detail(const FrictionDetailSignals& s, std::uint8_t counter, CanFrame& out);

bool unpack_imu(const CanFrame& f, ImuSignals& out);
bool unpack_steering(const CanFrame& f, SteeringSignals& out);
bool unpack_wheel_speed(const CanFrame& f, WheelSpeedSignals& out);  ///< 0x110 or 0x111
bool unpack_motor_current(const CanFrame& f, MotorCurrentSignals& out);  ///< 0x120 or 0x121
bool unpack_ground_speed(const CanFrame& f, GroundSpeedSignals& out);
bool unpack_beta_mu(const CanFrame& f, BetaMuSignals& out);
bool unpack_observer_state(const CanFrame& f, ObserverStateSignals& out);
bool unpack_betamu_info(const CanFrame& f, BetamuInfoSignals& out);
bool unpack_friction_detail(const CanFrame& f, FrictionDetailSignals& out);

/// Alive counter of a frame (byte 6, bits 0..3).
constexpr std::uint8_t frame_counter(const CanFrame& f) {
  return static_cast<std::uint8_t>(f.data[6] & 0x0Fu);
}

}  // namespace betamu::protocol
