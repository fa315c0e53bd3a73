// Tests of firmware/protocol's codec: CRC-8/SAE-J1850, frames computed by hand
// from the CAN matrix (docs/can-protocol.md), the encoding rule (rounding, saturation,
// NaN and +-Inf) and round trips of every frame.
#include "betamu/protocol/can_matrix.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include <CppUTest/TestHarness.h>

using namespace betamu::protocol;

namespace {

const float kNaN = std::numeric_limits<float>::quiet_NaN();
const float kInf = std::numeric_limits<float>::infinity();

void check_bytes(const std::uint8_t (&expected)[8], const CanFrame& f) {
  UNSIGNED_LONGS_EQUAL(8u, f.len);
  CHECK_FALSE(f.extended);
  CHECK_FALSE(f.remote);
  CHECK_FALSE(f.fd);
  for (int i = 0; i < 8; ++i) {
    UNSIGNED_LONGS_EQUAL_TEXT(expected[i], f.data[i], "byte differs");
  }
  for (int i = 8; i < 64; ++i) {
    UNSIGNED_LONGS_EQUAL(0u, f.data[i]);
  }
}

}  // namespace

TEST_GROUP(crc){};

TEST(crc, check_value_of_123456789_is_0x4b) {
  const char* s = "123456789";
  UNSIGNED_LONGS_EQUAL(0x4Bu,
                       crc8_sae_j1850(reinterpret_cast<const std::uint8_t*>(s), 9u));
}

TEST(crc, empty_input_is_init_xor_xorout) {
  UNSIGNED_LONGS_EQUAL(0x00u, crc8_sae_j1850(nullptr, 0u));  // 0xFF ^ 0xFF
}

TEST(crc, single_bytes_by_hand) {
  // One byte 0x00: register 0xFF, eight shifts with polynomial 0x1D:
  // FF->E3->DB->AB->4B->96->31->62->C4, xorout -> 0x3B.
  const std::uint8_t zero = 0x00;
  UNSIGNED_LONGS_EQUAL(0x3Bu, crc8_sae_j1850(&zero, 1u));
  // One byte 0xFF: register 0x00 after the XOR, stays 0, xorout -> 0xFF.
  const std::uint8_t ff = 0xFF;
  UNSIGNED_LONGS_EQUAL(0xFFu, crc8_sae_j1850(&ff, 1u));
}

TEST(crc, frame_crc_covers_id_low_high_then_bytes_0_to_6) {
  std::uint8_t data[8] = {0x88, 0x13, 0xD0, 0x07, 0x18, 0xFC, 0x73, 0x99};
  const std::uint8_t buf[9] = {0x00, 0x01, 0x88, 0x13, 0xD0, 0x07, 0x18, 0xFC, 0x73};
  UNSIGNED_LONGS_EQUAL(crc8_sae_j1850(buf, 9u), frame_crc(0x100, data));
  UNSIGNED_LONGS_EQUAL(0xD7u, frame_crc(0x100, data));
  data[7] = 0x00;  // byte 7 is not covered
  UNSIGNED_LONGS_EQUAL(0xD7u, frame_crc(0x100, data));
  // The identifier is covered: the same payload under 0x101 differs.
  CHECK(frame_crc(0x101, data) != 0xD7u);
  const std::uint8_t zeros[8] = {};
  UNSIGNED_LONGS_EQUAL(0x23u, frame_crc(0x100, zeros));
}

TEST_GROUP(frames){};

TEST(frames, imu_by_hand) {
  // YawRate 0.5 rad/s / 0.0001 = 5000 = 0x1388, LatAccel 2 m/s^2 / 0.001 = 2000
  // = 0x07D0, LongAccel -1 m/s^2 = -1000 = 0xFC18, all valid (0x7), counter 3.
  ImuSignals s;
  s.yaw_rate_radps = 0.5f;
  s.lat_accel_mps2 = 2.0f;
  s.long_accel_mps2 = -1.0f;
  s.yaw_rate_valid = s.lat_accel_valid = s.long_accel_valid = true;
  CanFrame f;
  pack_imu(s, 3, f);
  UNSIGNED_LONGS_EQUAL(0x100u, f.id);
  const std::uint8_t expected[8] = {0x88, 0x13, 0xD0, 0x07, 0x18, 0xFC, 0x73, 0xD7};
  check_bytes(expected, f);
  UNSIGNED_LONGS_EQUAL(3u, frame_counter(f));
}

TEST(frames, beta_mu_by_hand) {
  // beta -0.05 rad = -500 = 0xFE0C, mu 0.9 = 900 = 0x0384, v 20 m/s = 2000 =
  // 0x07D0, BetaValid and MuIdentified (0x3), counter 15.
  BetaMuSignals s;
  s.body_slip_angle_rad = -0.05f;
  s.road_friction = 0.9f;
  s.vehicle_speed_mps = 20.0f;
  s.status.flags.beta_valid = true;
  s.status.flags.mu_identified = true;
  CanFrame f;
  pack_beta_mu(s, 15, f);
  UNSIGNED_LONGS_EQUAL(0x200u, f.id);
  const std::uint8_t expected[8] = {0x0C, 0xFE, 0x84, 0x03, 0xD0, 0x07, 0x3F, 0xAA};
  check_bytes(expected, f);
}

TEST(frames, observer_state_by_hand) {
  // yaw 0.1 rad/s = 1000 = 0x03E8, alpha_f 0.02 rad = 200, alpha_r -0.01 rad =
  // -100 = 0xFF9C, FaultCode 5 in bits 4..7, counter 0.
  ObserverStateSignals s;
  s.yaw_rate_estimate_radps = 0.1f;
  s.front_slip_angle_rad = 0.02f;
  s.rear_slip_angle_rad = -0.01f;
  s.fault_code = 5;
  CanFrame f;
  pack_observer_state(s, 16, f);  // counter taken mod 16
  UNSIGNED_LONGS_EQUAL(0x201u, f.id);
  const std::uint8_t expected[8] = {0xE8, 0x03, 0xC8, 0x00, 0x9C, 0xFF, 0x50, 0x29};
  check_bytes(expected, f);
}

// 0x203 FRICTION_DETAIL. The expected bytes were computed independently of
// the codec (a bit-serial CRC-8/SAE-J1850 in Python, checked against the
// "123456789" -> 0x4B check value, over 0x03 0x02 then bytes 0..6).
TEST(frames, friction_detail_by_hand) {
  // MuLowerBound 0.85 = 850 = 0x0352, MuUncertainty 0.05 = 50 = 0x0032,
  // CorneringScale 1.0 = 1000 = 0x03E8, LowerBoundValid (bit 4) and
  // MuFromLateral (bit 6) = 0x5 in the status nibble, counter 7.
  FrictionDetailSignals s;
  s.mu_lower_bound = 0.85f;
  s.mu_uncertainty = 0.05f;
  s.cornering_scale = 1.0f;
  s.status.flags.lower_bound_valid = true;
  s.status.flags.mu_from_lateral = true;
  CanFrame f;
  pack_friction_detail(s, 7, f);
  UNSIGNED_LONGS_EQUAL(0x203u, f.id);
  const std::uint8_t expected[8] = {0x52, 0x03, 0x32, 0x00, 0xE8, 0x03, 0x57, 0x44};
  check_bytes(expected, f);
  UNSIGNED_LONGS_EQUAL(7u, frame_counter(f));
  FrictionDetailSignals d;
  CHECK_TRUE(unpack_friction_detail(f, d));
  DOUBLES_EQUAL(0.85, d.mu_lower_bound, 1e-6);
  DOUBLES_EQUAL(0.05, d.mu_uncertainty, 1e-6);
  DOUBLES_EQUAL(1.0, d.cornering_scale, 1e-6);
  CHECK_TRUE(d.status.flags.lower_bound_valid);
  CHECK_FALSE(d.status.flags.mu_from_longitudinal);
  CHECK_TRUE(d.status.flags.mu_from_lateral);
  CHECK_FALSE(d.status.flags.mu_held);

  // Every bit set, counter 15: MuUncertainty 2.0 (nothing known) = 2000 =
  // 0x07D0, CorneringScale 0.5 = 500 = 0x01F4, byte 6 = 0xFF.
  s = FrictionDetailSignals{};
  s.mu_uncertainty = 2.0f;
  s.cornering_scale = 0.5f;
  s.status.flags.lower_bound_valid = s.status.flags.mu_from_longitudinal =
      s.status.flags.mu_from_lateral = s.status.flags.mu_held = true;
  pack_friction_detail(s, 15, f);
  const std::uint8_t all_set[8] = {0x00, 0x00, 0xD0, 0x07, 0xF4, 0x01, 0xFF, 0xCD};
  check_bytes(all_set, f);

  // Everything 0 (counter 0): only the CRC is non-zero.
  pack_friction_detail(FrictionDetailSignals{}, 0, f);
  const std::uint8_t zeros[8] = {0, 0, 0, 0, 0, 0, 0, 0x6D};
  check_bytes(zeros, f);

  // Saturation and rounding: MuLowerBound 70 saturates at 65535, a negative
  // MuUncertainty at 0, CorneringScale 1.2344 rounds to 1234 = 0x04D2;
  // MuFromLongitudinal alone (bit 5), counter 17 taken mod 16 = 1.
  s = FrictionDetailSignals{};
  s.mu_lower_bound = 70.0f;
  s.mu_uncertainty = -0.3f;
  s.cornering_scale = 1.2344f;
  s.status.flags.mu_from_longitudinal = true;
  pack_friction_detail(s, 17, f);
  const std::uint8_t saturated[8] = {0xFF, 0xFF, 0x00, 0x00, 0xD2, 0x04, 0x21, 0x9D};
  check_bytes(saturated, f);
  CHECK_TRUE(unpack_friction_detail(f, d));
  DOUBLES_EQUAL(65.535, d.mu_lower_bound, 1e-4);
  DOUBLES_EQUAL(0.0, d.mu_uncertainty, 0.0);
  DOUBLES_EQUAL(1.234, d.cornering_scale, 1e-6);
}

TEST(frames, friction_detail_rounding_nan_and_infinities) {
  FrictionDetailSignals s;
  s.mu_lower_bound = 1.2346f;                        // 1234.6 -> 1235
  s.mu_uncertainty = kNaN;                           // NaN -> 0
  s.cornering_scale = kInf;                          // -> 65535
  CanFrame f;
  pack_friction_detail(s, 0, f);
  UNSIGNED_LONGS_EQUAL(1235u, f.data[0] | (f.data[1] << 8));
  UNSIGNED_LONGS_EQUAL(0u, f.data[2] | (f.data[3] << 8));
  UNSIGNED_LONGS_EQUAL(65535u, f.data[4] | (f.data[5] << 8));
  s.mu_lower_bound = -kInf;                          // -> 0
  s.mu_uncertainty = 0.0004f;                        // 0.4 -> 0
  s.cornering_scale = 0.0006f;                       // 0.6 -> 1
  pack_friction_detail(s, 0, f);
  UNSIGNED_LONGS_EQUAL(0u, f.data[0] | (f.data[1] << 8));
  UNSIGNED_LONGS_EQUAL(0u, f.data[2] | (f.data[3] << 8));
  UNSIGNED_LONGS_EQUAL(1u, f.data[4] | (f.data[5] << 8));
  UNSIGNED_LONGS_EQUAL(frame_crc(0x203, f.data), f.data[7]);
}

// Each status bit alone, set and then cleared, lands in its own bit of
// byte 6 (4 LowerBoundValid, 5 MuFromLongitudinal, 6 MuFromLateral, 7 MuHeld)
// and is read back alone.
TEST(frames, friction_detail_every_bit_set_and_cleared) {
  for (int b = 0; b < 4; ++b) {
    FrictionDetailSignals s;
    s.mu_uncertainty = 2.0f;
    s.status.flags.lower_bound_valid = (b == 0);
    s.status.flags.mu_from_longitudinal = (b == 1);
    s.status.flags.mu_from_lateral = (b == 2);
    s.status.flags.mu_held = (b == 3);
    CanFrame f;
    pack_friction_detail(s, 9, f);
    UNSIGNED_LONGS_EQUAL((1u << (4 + b)) | 9u, f.data[6]);
    UNSIGNED_LONGS_EQUAL(frame_crc(0x203, f.data), f.data[7]);
    FrictionDetailSignals d;
    CHECK_TRUE(unpack_friction_detail(f, d));
    CHECK_EQUAL(b == 0, d.status.flags.lower_bound_valid);
    CHECK_EQUAL(b == 1, d.status.flags.mu_from_longitudinal);
    CHECK_EQUAL(b == 2, d.status.flags.mu_from_lateral);
    CHECK_EQUAL(b == 3, d.status.flags.mu_held);
    // Cleared again: byte 6 is the counter alone.
    s.status.flags.lower_bound_valid = s.status.flags.mu_from_longitudinal =
        s.status.flags.mu_from_lateral = s.status.flags.mu_held = false;
    pack_friction_detail(s, 9, f);
    UNSIGNED_LONGS_EQUAL(9u, f.data[6]);
    CHECK_TRUE(unpack_friction_detail(f, d));
    CHECK_FALSE(d.status.flags.lower_bound_valid || d.status.flags.mu_from_longitudinal ||
                d.status.flags.mu_from_lateral || d.status.flags.mu_held);
  }
}

TEST(frames, fault_code_saturates_at_15) {
  ObserverStateSignals s;
  s.fault_code = 200;
  CanFrame f;
  pack_observer_state(s, 1, f);
  UNSIGNED_LONGS_EQUAL(0xF1u, f.data[6]);
  ObserverStateSignals d;
  CHECK_TRUE(unpack_observer_state(f, d));
  UNSIGNED_LONGS_EQUAL(15u, d.fault_code);
}

TEST(frames, reserved_bytes_are_zero_and_status_bits_placed) {
  SteeringSignals st;
  st.angle_rad = -7.0f;
  st.rate_radps = 3.0f;
  st.angle_valid = true;
  CanFrame f;
  pack_steering(st, 9, f);
  UNSIGNED_LONGS_EQUAL(0x101u, f.id);
  UNSIGNED_LONGS_EQUAL(0xA8u, f.data[0]);  // -7000 = 0xE4A8
  UNSIGNED_LONGS_EQUAL(0xE4u, f.data[1]);
  UNSIGNED_LONGS_EQUAL(0x2Cu, f.data[2]);  // 300 = 0x012C
  UNSIGNED_LONGS_EQUAL(0x01u, f.data[3]);
  UNSIGNED_LONGS_EQUAL(0u, f.data[4]);
  UNSIGNED_LONGS_EQUAL(0u, f.data[5]);
  UNSIGNED_LONGS_EQUAL(0x19u, f.data[6]);
  UNSIGNED_LONGS_EQUAL(frame_crc(0x101, f.data), f.data[7]);

  GroundSpeedSignals g;
  g.long_speed_mps = -2.5f;
  g.valid = true;
  pack_ground_speed(g, 0, f);
  UNSIGNED_LONGS_EQUAL(0x130u, f.id);
  UNSIGNED_LONGS_EQUAL(0x06u, f.data[0]);  // -250 = 0xFF06
  UNSIGNED_LONGS_EQUAL(0xFFu, f.data[1]);
  for (int i = 2; i < 6; ++i) UNSIGNED_LONGS_EQUAL(0u, f.data[i]);
  UNSIGNED_LONGS_EQUAL(0x10u, f.data[6]);

  WheelSpeedSignals w;
  w.right_radps = 1.0f;
  w.right_valid = true;
  pack_wheel_speed(kIdWheelSpeedRear, w, 2, f);
  UNSIGNED_LONGS_EQUAL(0x111u, f.id);
  UNSIGNED_LONGS_EQUAL(0x64u, f.data[2]);  // 100
  UNSIGNED_LONGS_EQUAL(0x22u, f.data[6]);  // RR valid = bit 5, counter 2
  for (int i = 4; i < 6; ++i) UNSIGNED_LONGS_EQUAL(0u, f.data[i]);

  MotorCurrentSignals m;
  m.left_a = -0.02f;
  m.left_valid = true;
  pack_motor_current(kIdMotorCurrentFront, m, 14, f);
  UNSIGNED_LONGS_EQUAL(0x120u, f.id);
  UNSIGNED_LONGS_EQUAL(0xFFu, f.data[0]);  // -1
  UNSIGNED_LONGS_EQUAL(0xFFu, f.data[1]);
  UNSIGNED_LONGS_EQUAL(0x1Eu, f.data[6]);

  BetamuInfoSignals info;
  info.version_major = 1;
  info.version_minor = 2;
  info.version_patch = 3;
  info.config_hash24 = 0xFFABCDEFu;  // only the low 24 bits go out
  pack_betamu_info(info, 4, f);
  UNSIGNED_LONGS_EQUAL(0x202u, f.id);
  const std::uint8_t head[7] = {1, 2, 3, 0xEF, 0xCD, 0xAB, 0x04};
  for (int i = 0; i < 7; ++i) UNSIGNED_LONGS_EQUAL(head[i], f.data[i]);
  UNSIGNED_LONGS_EQUAL(frame_crc(0x202, f.data), f.data[7]);
  BetamuInfoSignals d;
  CHECK_TRUE(unpack_betamu_info(f, d));
  UNSIGNED_LONGS_EQUAL(0xABCDEFu, d.config_hash24);
  UNSIGNED_LONGS_EQUAL(3u, d.version_patch);
}

TEST(frames, wrong_id_for_wheel_or_current_gives_an_invalid_frame) {
  CanFrame f;
  pack_wheel_speed(0x120, WheelSpeedSignals{}, 0, f);
  UNSIGNED_LONGS_EQUAL(0u, f.len);
  pack_motor_current(0x110, MotorCurrentSignals{}, 0, f);
  UNSIGNED_LONGS_EQUAL(0u, f.len);
}

TEST(frames, unpack_rejects_wrong_id_len_and_kind_and_leaves_out_untouched) {
  ImuSignals s;
  s.yaw_rate_radps = 0.25f;
  s.yaw_rate_valid = true;
  CanFrame f;
  pack_imu(s, 1, f);
  ImuSignals out;
  out.lat_accel_mps2 = 42.0f;
  CanFrame bad = f;
  bad.id = 0x101;
  CHECK_FALSE(unpack_imu(bad, out));
  bad = f;
  bad.len = 7;
  CHECK_FALSE(unpack_imu(bad, out));
  bad = f;
  bad.extended = true;
  CHECK_FALSE(unpack_imu(bad, out));
  bad = f;
  bad.remote = true;
  CHECK_FALSE(unpack_imu(bad, out));
  bad = f;
  bad.fd = true;
  CHECK_FALSE(unpack_imu(bad, out));
  DOUBLES_EQUAL(42.0, out.lat_accel_mps2, 0.0);
  DOUBLES_EQUAL(0.0, out.yaw_rate_radps, 0.0);
  CHECK_TRUE(unpack_imu(f, out));
  DOUBLES_EQUAL(0.25, out.yaw_rate_radps, 1e-6);
  DOUBLES_EQUAL(0.0, out.lat_accel_mps2, 0.0);
  CHECK_TRUE(out.yaw_rate_valid);
  CHECK_FALSE(out.lat_accel_valid);

  WheelSpeedSignals w;
  CHECK_FALSE(unpack_wheel_speed(f, w));
  MotorCurrentSignals m;
  CHECK_FALSE(unpack_motor_current(f, m));
  SteeringSignals st;
  CHECK_FALSE(unpack_steering(f, st));
  GroundSpeedSignals g;
  CHECK_FALSE(unpack_ground_speed(f, g));
  BetaMuSignals b;
  CHECK_FALSE(unpack_beta_mu(f, b));
  ObserverStateSignals o;
  CHECK_FALSE(unpack_observer_state(f, o));
  BetamuInfoSignals i;
  CHECK_FALSE(unpack_betamu_info(f, i));
  FrictionDetailSignals fd;
  fd.mu_lower_bound = 42.0f;
  CHECK_FALSE(unpack_friction_detail(f, fd));
  DOUBLES_EQUAL(42.0, fd.mu_lower_bound, 0.0);
  // A 0x203 frame of the wrong length or kind is refused too.
  pack_friction_detail(FrictionDetailSignals{}, 0, f);
  CHECK_TRUE(unpack_friction_detail(f, fd));
  bad = f;
  bad.len = 7;
  CHECK_FALSE(unpack_friction_detail(bad, fd));
  bad = f;
  bad.extended = true;
  CHECK_FALSE(unpack_friction_detail(bad, fd));
}

TEST(frames, next_counter_wraps_15_to_0) {
  UNSIGNED_LONGS_EQUAL(1u, next_counter(0));
  UNSIGNED_LONGS_EQUAL(15u, next_counter(14));
  UNSIGNED_LONGS_EQUAL(0u, next_counter(15));
}

TEST_GROUP(encoding){};

TEST(encoding, rounds_to_nearest_with_halves_away_from_zero) {
  // Scale 0.5 and 1 make the halves exact in binary floating point.
  LONGS_EQUAL(3, encode_int16(2.5f, 1.0f));
  LONGS_EQUAL(-3, encode_int16(-2.5f, 1.0f));
  LONGS_EQUAL(1, encode_int16(0.25f, 0.5f));    // 0.5 -> 1, not 0 (not banker's)
  LONGS_EQUAL(-1, encode_int16(-0.25f, 0.5f));  // -0.5 -> -1
  LONGS_EQUAL(2, encode_int16(2.4999f, 1.0f));
  LONGS_EQUAL(4, encode_int16(3.5f, 1.0f));  // nearbyint would also give 4; 2.5 above is the proof
  UNSIGNED_LONGS_EQUAL(3u, encode_uint16(2.5f, 1.0f));
  UNSIGNED_LONGS_EQUAL(1u, encode_uint16(0.25f, 0.5f));
  // The matrix's scales: nearest raw value.
  LONGS_EQUAL(12346, encode_int16(1.23456f, kScaleYawRate));
  LONGS_EQUAL(-12346, encode_int16(-1.23456f, kScaleYawRate));
  LONGS_EQUAL(123, encode_int16(2.4649f, kScaleMotorCurrent));  // 123.245 -> 123
  LONGS_EQUAL(124, encode_int16(2.4751f, kScaleMotorCurrent));  // 123.755 -> 124
}

TEST(encoding, saturates_at_and_beyond_the_raw_limits) {
  // int16 at the limits, just inside, just beyond, far beyond.
  LONGS_EQUAL(32767, encode_int16(3.2767f, kScaleYawRate));
  LONGS_EQUAL(-32768, encode_int16(-3.2768f, kScaleYawRate));
  LONGS_EQUAL(32767, encode_int16(3.2768f, kScaleYawRate));
  LONGS_EQUAL(-32768, encode_int16(-3.2769f, kScaleYawRate));
  LONGS_EQUAL(32767, encode_int16(1e30f, kScaleYawRate));
  LONGS_EQUAL(-32768, encode_int16(-1e30f, kScaleYawRate));
  LONGS_EQUAL(32766, encode_int16(32766.0f, 1.0f));
  LONGS_EQUAL(32767, encode_int16(32767.4f, 1.0f));
  LONGS_EQUAL(32767, encode_int16(32767.5f, 1.0f));
  LONGS_EQUAL(-32768, encode_int16(-32768.5f, 1.0f));
  // uint16: negative values saturate at 0.
  UNSIGNED_LONGS_EQUAL(65535u, encode_uint16(65.535f, kScaleFriction));
  UNSIGNED_LONGS_EQUAL(65535u, encode_uint16(65.536f, kScaleFriction));
  UNSIGNED_LONGS_EQUAL(65535u, encode_uint16(1e9f, kScaleFriction));
  UNSIGNED_LONGS_EQUAL(0u, encode_uint16(-0.1f, kScaleFriction));
  UNSIGNED_LONGS_EQUAL(0u, encode_uint16(-0.0004f, kScaleFriction));  // -0.4 -> 0
  UNSIGNED_LONGS_EQUAL(0u, encode_uint16(-1e9f, kScaleFriction));
}

TEST(encoding, nan_is_raw_zero_and_infinities_saturate) {
  LONGS_EQUAL(0, encode_int16(kNaN, kScaleYawRate));
  LONGS_EQUAL(0, encode_int16(-kNaN, kScaleYawRate));
  UNSIGNED_LONGS_EQUAL(0u, encode_uint16(kNaN, kScaleFriction));
  LONGS_EQUAL(32767, encode_int16(kInf, kScaleYawRate));
  LONGS_EQUAL(-32768, encode_int16(-kInf, kScaleYawRate));
  UNSIGNED_LONGS_EQUAL(65535u, encode_uint16(kInf, kScaleFriction));
  UNSIGNED_LONGS_EQUAL(0u, encode_uint16(-kInf, kScaleFriction));

  // Through a whole frame: NaN encodes as 0 and every decoded value is finite.
  BetaMuSignals s;
  s.body_slip_angle_rad = kNaN;
  s.road_friction = kInf;
  s.vehicle_speed_mps = -kInf;
  CanFrame f;
  pack_beta_mu(s, 0, f);
  UNSIGNED_LONGS_EQUAL(0x00u, f.data[0]);
  UNSIGNED_LONGS_EQUAL(0x00u, f.data[1]);
  UNSIGNED_LONGS_EQUAL(0xFFu, f.data[2]);
  UNSIGNED_LONGS_EQUAL(0xFFu, f.data[3]);
  UNSIGNED_LONGS_EQUAL(0x00u, f.data[4]);
  UNSIGNED_LONGS_EQUAL(0x80u, f.data[5]);
  BetaMuSignals d;
  CHECK_TRUE(unpack_beta_mu(f, d));
  DOUBLES_EQUAL(0.0, d.body_slip_angle_rad, 0.0);
  DOUBLES_EQUAL(65.535, d.road_friction, 1e-4);
  DOUBLES_EQUAL(-327.68, d.vehicle_speed_mps, 1e-3);
}

TEST(encoding, bad_scale_encodes_zero) {
  LONGS_EQUAL(0, encode_int16(1.0f, 0.0f));
  LONGS_EQUAL(0, encode_int16(1.0f, -1.0f));
  LONGS_EQUAL(0, encode_int16(1.0f, kNaN));
  UNSIGNED_LONGS_EQUAL(0u, encode_uint16(1.0f, kInf));
}

TEST_GROUP(round_trip){};

// Every raw value of a signal survives decode then encode unchanged, and the
// decoded value is raw * scale; checked exhaustively over the int16 range for
// each scale of the matrix.
TEST(round_trip, every_raw_value_of_every_scale) {
  const float scales[] = {kScaleYawRate,  kScaleAccel,        kScaleSteerAngle,
                          kScaleSteerRate, kScaleWheelSpeed,  kScaleMotorCurrent,
                          kScaleLongSpeed, kScaleSlipAngle,   kScaleFriction,
                          kScaleVehicleSpeed, kScaleMuLowerBound, kScaleMuUncertainty,
                          kScaleCorneringScale};
  for (float scale : scales) {
    for (std::int32_t raw = -32768; raw <= 32767; ++raw) {
      const float phys = static_cast<float>(raw) * scale;
      const std::int16_t back = encode_int16(phys, scale);
      if (back != raw) {
        FAIL("int16 raw value does not survive decode/encode");
      }
    }
    for (std::int32_t raw = 0; raw <= 65535; ++raw) {
      const float phys = static_cast<float>(raw) * scale;
      if (encode_uint16(phys, scale) != raw) {
        FAIL("uint16 raw value does not survive decode/encode");
      }
    }
  }
}

TEST(round_trip, frames_with_limits_negatives_and_flags) {
  ImuSignals imu;
  imu.yaw_rate_radps = -3.2768f;
  imu.lat_accel_mps2 = 32.767f;
  imu.long_accel_mps2 = -0.001f;
  imu.lat_accel_valid = true;
  CanFrame f;
  pack_imu(imu, 7, f);
  ImuSignals imu2;
  CHECK_TRUE(unpack_imu(f, imu2));
  DOUBLES_EQUAL(-3.2768, imu2.yaw_rate_radps, 1e-6);
  DOUBLES_EQUAL(32.767, imu2.lat_accel_mps2, 1e-5);
  DOUBLES_EQUAL(-0.001, imu2.long_accel_mps2, 1e-7);
  CHECK_FALSE(imu2.yaw_rate_valid);
  CHECK_TRUE(imu2.lat_accel_valid);
  CHECK_FALSE(imu2.long_accel_valid);
  UNSIGNED_LONGS_EQUAL(7u, frame_counter(f));

  // Beyond the limits: decoded as the saturated value.
  imu.yaw_rate_radps = 10.0f;
  imu.lat_accel_mps2 = -100.0f;
  pack_imu(imu, 7, f);
  CHECK_TRUE(unpack_imu(f, imu2));
  DOUBLES_EQUAL(3.2767, imu2.yaw_rate_radps, 1e-6);
  DOUBLES_EQUAL(-32.768, imu2.lat_accel_mps2, 1e-5);

  SteeringSignals st;
  st.angle_rad = -32.768f;
  st.rate_radps = 327.67f;
  st.angle_valid = true;
  pack_steering(st, 15, f);
  SteeringSignals st2;
  CHECK_TRUE(unpack_steering(f, st2));
  DOUBLES_EQUAL(-32.768, st2.angle_rad, 1e-5);
  DOUBLES_EQUAL(327.67, st2.rate_radps, 1e-4);
  CHECK_TRUE(st2.angle_valid);

  for (std::uint32_t id : {kIdWheelSpeedFront, kIdWheelSpeedRear}) {
    WheelSpeedSignals w;
    w.left_radps = -12.34f;
    w.right_radps = 327.67f;
    w.left_valid = true;
    pack_wheel_speed(id, w, 0, f);
    UNSIGNED_LONGS_EQUAL(id, f.id);
    WheelSpeedSignals w2;
    CHECK_TRUE(unpack_wheel_speed(f, w2));
    DOUBLES_EQUAL(-12.34, w2.left_radps, 1e-5);
    DOUBLES_EQUAL(327.67, w2.right_radps, 1e-4);
    CHECK_TRUE(w2.left_valid);
    CHECK_FALSE(w2.right_valid);
  }
  for (std::uint32_t id : {kIdMotorCurrentFront, kIdMotorCurrentRear}) {
    MotorCurrentSignals m;
    m.left_a = -655.36f;
    m.right_a = 655.34f;
    m.right_valid = true;
    pack_motor_current(id, m, 0, f);
    UNSIGNED_LONGS_EQUAL(id, f.id);
    MotorCurrentSignals m2;
    CHECK_TRUE(unpack_motor_current(f, m2));
    DOUBLES_EQUAL(-655.36, m2.left_a, 1e-4);
    DOUBLES_EQUAL(655.34, m2.right_a, 1e-4);
    CHECK_FALSE(m2.left_valid);
    CHECK_TRUE(m2.right_valid);
  }
  GroundSpeedSignals g;
  g.long_speed_mps = -327.68f;
  g.valid = true;
  pack_ground_speed(g, 0, f);
  GroundSpeedSignals g2;
  CHECK_TRUE(unpack_ground_speed(f, g2));
  DOUBLES_EQUAL(-327.68, g2.long_speed_mps, 1e-4);
  CHECK_TRUE(g2.valid);

  BetaMuSignals b;
  b.body_slip_angle_rad = 3.2767f;
  b.road_friction = 65.535f;
  b.vehicle_speed_mps = -1.0f;
  b.status.flags.degraded = true;
  b.status.flags.tire_saturation = true;
  pack_beta_mu(b, 0, f);
  BetaMuSignals b2;
  CHECK_TRUE(unpack_beta_mu(f, b2));
  DOUBLES_EQUAL(3.2767, b2.body_slip_angle_rad, 1e-6);
  DOUBLES_EQUAL(65.535, b2.road_friction, 1e-4);
  DOUBLES_EQUAL(-1.0, b2.vehicle_speed_mps, 1e-6);
  CHECK_FALSE(b2.status.flags.beta_valid);
  CHECK_FALSE(b2.status.flags.mu_identified);
  CHECK_TRUE(b2.status.flags.degraded);
  CHECK_TRUE(b2.status.flags.tire_saturation);

  ObserverStateSignals o;
  o.yaw_rate_estimate_radps = -0.0001f;
  o.front_slip_angle_rad = -3.2768f;
  o.rear_slip_angle_rad = 3.2767f;
  o.fault_code = 15;
  pack_observer_state(o, 3, f);
  ObserverStateSignals o2;
  CHECK_TRUE(unpack_observer_state(f, o2));
  DOUBLES_EQUAL(-0.0001, o2.yaw_rate_estimate_radps, 1e-8);
  DOUBLES_EQUAL(-3.2768, o2.front_slip_angle_rad, 1e-6);
  DOUBLES_EQUAL(3.2767, o2.rear_slip_angle_rad, 1e-6);
  UNSIGNED_LONGS_EQUAL(15u, o2.fault_code);
}
