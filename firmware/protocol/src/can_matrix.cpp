// betamu CAN matrix, version 1.2: pack and unpack, CRC-8/SAE-J1850, encoding rule.
// See ../include/betamu/protocol/can_matrix.hpp and docs/can-protocol.md.
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/frame_table.hpp"

#include <cmath>

namespace betamu::protocol {
namespace {

// CRC-8/SAE-J1850 table for polynomial 0x1D (MSB first), built at compile time.
struct Crc8Table {
  std::uint8_t v[256];
};

constexpr Crc8Table make_crc8_table() {
  Crc8Table t{};
  for (std::uint32_t i = 0; i < 256u; ++i) {
    std::uint32_t c = i;
    for (std::uint32_t b = 0; b < 8u; ++b) {
      c = (c & 0x80u) != 0u ? ((c << 1) ^ 0x1Du) : (c << 1);
      c &= 0xFFu;
    }
    t.v[i] = static_cast<std::uint8_t>(c);
  }
  return t;
}

constexpr Crc8Table kCrc8 = make_crc8_table();
static_assert(kCrc8.v[1] == 0x1D, "CRC-8 table: polynomial 0x1D");

// Rounds physical / scale to the nearest integer (halves away from zero) in
// single precision and clamps it to [lo, hi]. NaN gives 0; +-Inf saturate.
float scaled_rounded_clamped(float physical, float scale, float lo, float hi) {
  if (std::isnan(physical) || !(scale > 0.0f) || std::isinf(scale)) {
    return 0.0f;
  }
  const float r = std::round(physical / scale);  // float overload: half away from zero
  if (r >= hi) return hi;  // also +Inf
  if (r <= lo) return lo;  // also -Inf
  return r;
}

void put_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFFu);
  p[1] = static_cast<std::uint8_t>((v >> 8) & 0xFFu);
}

void put_i16(std::uint8_t* p, std::int16_t v) { put_u16(p, static_cast<std::uint16_t>(v)); }

std::uint16_t get_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(static_cast<std::uint32_t>(p[0]) |
                                    (static_cast<std::uint32_t>(p[1]) << 8));
}

std::int16_t get_i16(const std::uint8_t* p) {
  const std::uint16_t u = get_u16(p);
  // Two's complement without implementation-defined narrowing.
  return u >= 0x8000u ? static_cast<std::int16_t>(static_cast<std::int32_t>(u) - 0x10000)
                      : static_cast<std::int16_t>(u);
}

float decode_i16(const std::uint8_t* p, float scale) {
  return static_cast<float>(get_i16(p)) * scale;
}

float decode_u16(const std::uint8_t* p, float scale) {
  return static_cast<float>(get_u16(p)) * scale;
}

std::uint8_t bit(bool b, std::uint32_t pos) {
  return static_cast<std::uint8_t>((b ? 1u : 0u) << pos);
}

bool has_bit(std::uint8_t byte, std::uint32_t pos) { return ((byte >> pos) & 1u) != 0u; }

// Starts a frame of the matrix: classic, 11-bit, DLC 8, all data bytes 0.
void begin(std::uint32_t id, CanFrame& out) {
  out = CanFrame{};
  out.id = id;
  out.len = kDlc;
}

// Byte 6 (counter, status nibble) and byte 7 (CRC).
void finish(std::uint8_t status_nibble, std::uint8_t counter, CanFrame& out) {
  out.data[6] = static_cast<std::uint8_t>(((status_nibble & 0x0Fu) << 4) | (counter & 0x0Fu));
  out.data[7] = frame_crc(out.id, out.data);
}

// A frame the unpack functions accept: classic data frame, 11-bit, given id, DLC 8.
bool shape_ok(const CanFrame& f, std::uint32_t id) {
  return f.id == id && f.len == kDlc && !f.extended && !f.remote && !f.fd;
}

}  // namespace

std::uint8_t crc8_sae_j1850(const std::uint8_t* data, std::uint32_t len) {
  std::uint8_t crc = 0xFFu;
  for (std::uint32_t i = 0; i < len; ++i) {
    crc = kCrc8.v[static_cast<std::uint8_t>(crc ^ data[i])];
  }
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

std::uint8_t frame_crc(std::uint32_t id, const std::uint8_t* data8) {
  std::uint8_t buf[9];
  buf[0] = static_cast<std::uint8_t>(id & 0xFFu);
  buf[1] = static_cast<std::uint8_t>((id >> 8) & 0xFFu);
  for (std::uint32_t i = 0; i < 7u; ++i) {
    buf[2u + i] = data8[i];
  }
  return crc8_sae_j1850(buf, 9u);
}

std::int16_t encode_int16(float physical, float scale) {
  return static_cast<std::int16_t>(
      scaled_rounded_clamped(physical, scale, -32768.0f, 32767.0f));
}

std::uint16_t encode_uint16(float physical, float scale) {
  return static_cast<std::uint16_t>(scaled_rounded_clamped(physical, scale, 0.0f, 65535.0f));
}

// ---------------------------------------------------------------- pack

void pack_imu(const ImuSignals& s, std::uint8_t counter, CanFrame& out) {
  begin(kIdImu, out);
  put_i16(&out.data[0], encode_int16(s.yaw_rate_radps, kScaleYawRate));
  put_i16(&out.data[2], encode_int16(s.lat_accel_mps2, kScaleAccel));
  put_i16(&out.data[4], encode_int16(s.long_accel_mps2, kScaleAccel));
  finish(static_cast<std::uint8_t>(bit(s.yaw_rate_valid, 0) | bit(s.lat_accel_valid, 1) |
                                   bit(s.long_accel_valid, 2)),
         counter, out);
}

void pack_steering(const SteeringSignals& s, std::uint8_t counter, CanFrame& out) {
  begin(kIdSteering, out);
  put_i16(&out.data[0], encode_int16(s.angle_rad, kScaleSteerAngle));
  put_i16(&out.data[2], encode_int16(s.rate_radps, kScaleSteerRate));
  finish(bit(s.angle_valid, 0), counter, out);
}

void pack_wheel_speed(std::uint32_t id, const WheelSpeedSignals& s, std::uint8_t counter,
                      CanFrame& out) {
  begin(id, out);
  if (id != kIdWheelSpeedFront && id != kIdWheelSpeedRear) {
    out.len = 0;  // not a wheel-speed id: a frame every receiver rejects
    return;
  }
  put_i16(&out.data[0], encode_int16(s.left_radps, kScaleWheelSpeed));
  put_i16(&out.data[2], encode_int16(s.right_radps, kScaleWheelSpeed));
  finish(static_cast<std::uint8_t>(bit(s.left_valid, 0) | bit(s.right_valid, 1)), counter, out);
}

void pack_motor_current(std::uint32_t id, const MotorCurrentSignals& s, std::uint8_t counter,
                        CanFrame& out) {
  begin(id, out);
  if (id != kIdMotorCurrentFront && id != kIdMotorCurrentRear) {
    out.len = 0;  // not a motor-current id: a frame every receiver rejects
    return;
  }
  put_i16(&out.data[0], encode_int16(s.left_a, kScaleMotorCurrent));
  put_i16(&out.data[2], encode_int16(s.right_a, kScaleMotorCurrent));
  finish(static_cast<std::uint8_t>(bit(s.left_valid, 0) | bit(s.right_valid, 1)), counter, out);
}

void pack_ground_speed(const GroundSpeedSignals& s, std::uint8_t counter, CanFrame& out) {
  begin(kIdGroundSpeed, out);
  put_i16(&out.data[0], encode_int16(s.long_speed_mps, kScaleLongSpeed));
  finish(bit(s.valid, 0), counter, out);
}

void pack_beta_mu(const BetaMuSignals& s, std::uint8_t counter, CanFrame& out) {
  begin(kIdBetaMu, out);
  put_i16(&out.data[0], encode_int16(s.body_slip_angle_rad, kScaleSlipAngle));
  put_u16(&out.data[2], encode_uint16(s.road_friction, kScaleFriction));
  put_i16(&out.data[4], encode_int16(s.vehicle_speed_mps, kScaleVehicleSpeed));
  finish(static_cast<std::uint8_t>(s.status.value & 0x0Fu), counter, out);
}

void pack_observer_state(const ObserverStateSignals& s, std::uint8_t counter, CanFrame& out) {
  begin(kIdObserverState, out);
  put_i16(&out.data[0], encode_int16(s.yaw_rate_estimate_radps, kScaleYawRate));
  put_i16(&out.data[2], encode_int16(s.front_slip_angle_rad, kScaleSlipAngle));
  put_i16(&out.data[4], encode_int16(s.rear_slip_angle_rad, kScaleSlipAngle));
  const std::uint8_t code = s.fault_code > 15u ? std::uint8_t{15u} : s.fault_code;  // saturate
  finish(code, counter, out);
}

void pack_betamu_info(const BetamuInfoSignals& s, std::uint8_t counter, CanFrame& out) {
  begin(kIdBetamuInfo, out);
  out.data[0] = s.version_major;
  out.data[1] = s.version_minor;
  out.data[2] = s.version_patch;
  out.data[3] = static_cast<std::uint8_t>(s.config_hash24 & 0xFFu);
  out.data[4] = static_cast<std::uint8_t>((s.config_hash24 >> 8) & 0xFFu);
  out.data[5] = static_cast<std::uint8_t>((s.config_hash24 >> 16) & 0xFFu);
  finish(0u, counter, out);
}

void pack_friction_detail(const FrictionDetailSignals& s, std::uint8_t counter, CanFrame& out) {
  begin(kIdFrictionDetail, out);
  put_u16(&out.data[0], encode_uint16(s.mu_lower_bound, kScaleMuLowerBound));
  put_u16(&out.data[2], encode_uint16(s.mu_uncertainty, kScaleMuUncertainty));
  put_u16(&out.data[4], encode_uint16(s.cornering_scale, kScaleCorneringScale));
  finish(static_cast<std::uint8_t>(s.status.value & 0x0Fu), counter, out);
}

// ---------------------------------------------------------------- unpack

bool unpack_imu(const CanFrame& f, ImuSignals& out) {
  if (!shape_ok(f, kIdImu)) return false;
  out.yaw_rate_radps = decode_i16(&f.data[0], kScaleYawRate);
  out.lat_accel_mps2 = decode_i16(&f.data[2], kScaleAccel);
  out.long_accel_mps2 = decode_i16(&f.data[4], kScaleAccel);
  out.yaw_rate_valid = has_bit(f.data[6], 4);
  out.lat_accel_valid = has_bit(f.data[6], 5);
  out.long_accel_valid = has_bit(f.data[6], 6);
  return true;
}

bool unpack_steering(const CanFrame& f, SteeringSignals& out) {
  if (!shape_ok(f, kIdSteering)) return false;
  out.angle_rad = decode_i16(&f.data[0], kScaleSteerAngle);
  out.rate_radps = decode_i16(&f.data[2], kScaleSteerRate);
  out.angle_valid = has_bit(f.data[6], 4);
  return true;
}

bool unpack_wheel_speed(const CanFrame& f, WheelSpeedSignals& out) {
  if (!shape_ok(f, kIdWheelSpeedFront) && !shape_ok(f, kIdWheelSpeedRear)) return false;
  out.left_radps = decode_i16(&f.data[0], kScaleWheelSpeed);
  out.right_radps = decode_i16(&f.data[2], kScaleWheelSpeed);
  out.left_valid = has_bit(f.data[6], 4);
  out.right_valid = has_bit(f.data[6], 5);
  return true;
}

bool unpack_motor_current(const CanFrame& f, MotorCurrentSignals& out) {
  if (!shape_ok(f, kIdMotorCurrentFront) && !shape_ok(f, kIdMotorCurrentRear)) return false;
  out.left_a = decode_i16(&f.data[0], kScaleMotorCurrent);
  out.right_a = decode_i16(&f.data[2], kScaleMotorCurrent);
  out.left_valid = has_bit(f.data[6], 4);
  out.right_valid = has_bit(f.data[6], 5);
  return true;
}

bool unpack_ground_speed(const CanFrame& f, GroundSpeedSignals& out) {
  if (!shape_ok(f, kIdGroundSpeed)) return false;
  out.long_speed_mps = decode_i16(&f.data[0], kScaleLongSpeed);
  out.valid = has_bit(f.data[6], 4);
  return true;
}

bool unpack_beta_mu(const CanFrame& f, BetaMuSignals& out) {
  if (!shape_ok(f, kIdBetaMu)) return false;
  out.body_slip_angle_rad = decode_i16(&f.data[0], kScaleSlipAngle);
  out.road_friction = decode_u16(&f.data[2], kScaleFriction);
  out.vehicle_speed_mps = decode_i16(&f.data[4], kScaleVehicleSpeed);
  out.status.value = static_cast<std::uint8_t>((f.data[6] >> 4) & 0x0Fu);
  return true;
}

bool unpack_observer_state(const CanFrame& f, ObserverStateSignals& out) {
  if (!shape_ok(f, kIdObserverState)) return false;
  out.yaw_rate_estimate_radps = decode_i16(&f.data[0], kScaleYawRate);
  out.front_slip_angle_rad = decode_i16(&f.data[2], kScaleSlipAngle);
  out.rear_slip_angle_rad = decode_i16(&f.data[4], kScaleSlipAngle);
  out.fault_code = static_cast<std::uint8_t>((f.data[6] >> 4) & 0x0Fu);
  return true;
}

bool unpack_betamu_info(const CanFrame& f, BetamuInfoSignals& out) {
  if (!shape_ok(f, kIdBetamuInfo)) return false;
  out.version_major = f.data[0];
  out.version_minor = f.data[1];
  out.version_patch = f.data[2];
  out.config_hash24 = static_cast<std::uint32_t>(f.data[3]) |
                      (static_cast<std::uint32_t>(f.data[4]) << 8) |
                      (static_cast<std::uint32_t>(f.data[5]) << 16);
  return true;
}

bool unpack_friction_detail(const CanFrame& f, FrictionDetailSignals& out) {
  if (!shape_ok(f, kIdFrictionDetail)) return false;
  out.mu_lower_bound = decode_u16(&f.data[0], kScaleMuLowerBound);
  out.mu_uncertainty = decode_u16(&f.data[2], kScaleMuUncertainty);
  out.cornering_scale = decode_u16(&f.data[4], kScaleCorneringScale);
  out.status.value = static_cast<std::uint8_t>((f.data[6] >> 4) & 0x0Fu);
  return true;
}

// ------------------------------------------------ the frame table's adapters

bool unpack_imu_signals(const CanFrame& f, RxSignals& out) {
  ImuSignals s;
  if (!unpack_imu(f, s)) return false;
  out = RxSignals{{s.yaw_rate_radps, s.lat_accel_mps2, s.long_accel_mps2},
                  {s.yaw_rate_valid, s.lat_accel_valid, s.long_accel_valid}};
  return true;
}

bool unpack_steering_signals(const CanFrame& f, RxSignals& out) {
  SteeringSignals s;
  if (!unpack_steering(f, s)) return false;
  out = RxSignals{{s.angle_rad}, {s.angle_valid}};
  return true;
}

bool unpack_wheel_speed_signals(const CanFrame& f, RxSignals& out) {
  WheelSpeedSignals s;
  if (!unpack_wheel_speed(f, s)) return false;
  out = RxSignals{{s.left_radps, s.right_radps}, {s.left_valid, s.right_valid}};
  return true;
}

bool unpack_motor_current_signals(const CanFrame& f, RxSignals& out) {
  MotorCurrentSignals s;
  if (!unpack_motor_current(f, s)) return false;
  out = RxSignals{{s.left_a, s.right_a}, {s.left_valid, s.right_valid}};
  return true;
}

bool unpack_ground_speed_signals(const CanFrame& f, RxSignals& out) {
  GroundSpeedSignals s;
  if (!unpack_ground_speed(f, s)) return false;
  out = RxSignals{{s.long_speed_mps}, {s.valid}};
  return true;
}

}  // namespace betamu::protocol
