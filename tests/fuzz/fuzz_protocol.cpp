// Fuzz target: the CAN codec and the receive checks (firmware/protocol) on a
// fuzzed stream of timed frames. Each record of the input is one frame:
//   byte 0   bits 0..2 identifier (the 7 input frames, or bytes 11..12 as a raw id),
//            bit 3 write the right CRC (else the fuzzed byte 7 stays),
//            bit 4 extended, bit 5 remote, bit 6 FD, bit 7 length from byte 1
//   byte 1   length (bit 7 of byte 0), bit 7: the time goes back by bytes 10..11
//   bytes 2..9 data bytes 0..7
//   bytes 10..11 time step, us (little endian)
// Invariants, each against an independent statement (the header's rules, the
// DBC file config/can/betamu.dbc, a bitwise CRC):
// - the verdict is the one rx_check.hpp states: UnknownId for extended,
//   remote, FD and non-input frames (no entry changes); BadDlc for len != 8;
//   BadCrc when byte 7 is not the CRC-8/SAE-J1850 over id and bytes 0..6;
//   RepeatedCounter when the counter equals the last accepted one; else
//   Accepted, with the entry's counts, last counter, time and lost frames
//   (counter step - 1, or round(gap / 10 ms) - 1 after a gap over 100 ms)
//   following that rule exactly, counts saturating;
// - every accepted frame unpacks, its decoded values equal the DBC's
//   raw * factor + offset and lie within the DBC's [minimum, maximum], its
//   Valid bits are the DBC's bits, and pack(unpack(frame)) with its counter
//   gives back the same signals and a frame the checks accept;
// - unpack of a frame of another shape returns false and writes nothing.
#include <cmath>
#include <cstring>
#include <string>

#include "betamu/canlog/dbc.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/rx_check.hpp"
#include "fuzz_support.hpp"

namespace protocol = betamu::protocol;
using betamu::hal::CanFrame;
using protocol::RxMsg;
using protocol::RxVerdict;

namespace {

betamu::canlog::Dbc g_dbc;

const std::uint32_t kIds[7] = {protocol::kIdImu,
                               protocol::kIdSteering,
                               protocol::kIdWheelSpeedFront,
                               protocol::kIdWheelSpeedRear,
                               protocol::kIdMotorCurrentFront,
                               protocol::kIdMotorCurrentRear,
                               protocol::kIdGroundSpeed};

std::uint8_t ref_crc(std::uint32_t id, const std::uint8_t* d) {
  std::uint8_t bytes[9] = {static_cast<std::uint8_t>(id & 0xFFu),
                           static_cast<std::uint8_t>((id >> 8) & 0xFFu)};
  for (int i = 0; i < 7; ++i) bytes[2 + i] = d[i];
  std::uint8_t crc = 0xFF;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) {
      crc = static_cast<std::uint8_t>((crc & 0x80u) ? ((crc << 1) ^ 0x1Du) : (crc << 1));
    }
  }
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

/// The DBC's value of a signal (Intel byte order, as every signal of the matrix).
double dbc_value(const betamu::canlog::DbcSignal& s, const std::uint8_t* d) {
  std::uint64_t raw = 0;
  for (int i = 7; i >= 0; --i) raw = (raw << 8) | d[i];
  raw >>= s.start_bit;
  if (s.length < 64) raw &= (1ull << s.length) - 1u;
  double v = static_cast<double>(raw);
  if (s.is_signed && s.length < 64 && (raw >> (s.length - 1)) != 0u) {
    v -= static_cast<double>(1ull << s.length);
  }
  return v * s.factor + s.offset;
}

/// Checks one decoded physical value against the DBC signal `name`.
void expect_signal(const CanFrame& f, const char* name, double decoded) {
  const betamu::canlog::DbcMessage* m = g_dbc.find_message(f.id);
  FUZZ_CHECK(m != nullptr, "no DBC message 0x%X", f.id);
  const betamu::canlog::DbcSignal* s = m->find_signal(name);
  FUZZ_CHECK(s != nullptr, "no DBC signal %s", name);
  const double want = dbc_value(*s, f.data);
  // The codec computes in float: raw * scale with one rounding.
  FUZZ_CHECK(std::fabs(decoded - want) <= 1e-6 * (1.0 + std::fabs(want)),
             "%s: decoded %.9g, DBC %.9g", name, decoded, want);
  // Bounds as the nearest float (-32.768 is -32.7680016 in float).
  FUZZ_CHECK(std::isfinite(decoded) && decoded >= s->minimum - 1e-6 * (1.0 + std::fabs(s->minimum)) &&
                 decoded <= s->maximum + 1e-6 * (1.0 + std::fabs(s->maximum)),
             "%s = %.9g outside [%g, %g]", name, decoded, s->minimum, s->maximum);
}

void expect_bit(const CanFrame& f, const char* name, bool decoded) {
  expect_signal(f, name, decoded ? 1.0 : 0.0);
}

/// Decodes an accepted frame, checks it against the DBC, re-packs it and
/// checks the round trip.
void check_accepted(const CanFrame& f) {
  const std::uint8_t counter = protocol::frame_counter(f);
  CanFrame back;
  switch (protocol::rx_msg_of(f.id)) {
    case RxMsg::Imu: {
      protocol::ImuSignals s, t;
      FUZZ_CHECK(protocol::unpack_imu(f, s), "unpack_imu");
      expect_signal(f, "YawRate", s.yaw_rate_radps);
      expect_signal(f, "LatAccel", s.lat_accel_mps2);
      expect_signal(f, "LongAccel", s.long_accel_mps2);
      expect_bit(f, "YawRateValid", s.yaw_rate_valid);
      expect_bit(f, "LatAccelValid", s.lat_accel_valid);
      expect_bit(f, "LongAccelValid", s.long_accel_valid);
      protocol::pack_imu(s, counter, back);
      FUZZ_CHECK(protocol::unpack_imu(back, t), "unpack_imu(pack)");
      FUZZ_CHECK(t.yaw_rate_radps == s.yaw_rate_radps && t.lat_accel_mps2 == s.lat_accel_mps2 &&
                     t.long_accel_mps2 == s.long_accel_mps2 && t.yaw_rate_valid == s.yaw_rate_valid &&
                     t.lat_accel_valid == s.lat_accel_valid && t.long_accel_valid == s.long_accel_valid,
                 "IMU round trip");
      break;
    }
    case RxMsg::Steering: {
      protocol::SteeringSignals s, t;
      FUZZ_CHECK(protocol::unpack_steering(f, s), "unpack_steering");
      expect_signal(f, "SteeringWheelAngle", s.angle_rad);
      expect_signal(f, "SteeringWheelRate", s.rate_radps);
      expect_bit(f, "SteeringAngleValid", s.angle_valid);
      protocol::pack_steering(s, counter, back);
      FUZZ_CHECK(protocol::unpack_steering(back, t), "unpack_steering(pack)");
      FUZZ_CHECK(t.angle_rad == s.angle_rad && t.rate_radps == s.rate_radps &&
                     t.angle_valid == s.angle_valid,
                 "STEERING round trip");
      break;
    }
    case RxMsg::WheelSpeedFront:
    case RxMsg::WheelSpeedRear: {
      const bool front = f.id == protocol::kIdWheelSpeedFront;
      protocol::WheelSpeedSignals s, t;
      FUZZ_CHECK(protocol::unpack_wheel_speed(f, s), "unpack_wheel_speed");
      expect_signal(f, front ? "WheelSpeedFL" : "WheelSpeedRL", s.left_radps);
      expect_signal(f, front ? "WheelSpeedFR" : "WheelSpeedRR", s.right_radps);
      expect_bit(f, front ? "WheelSpeedFLValid" : "WheelSpeedRLValid", s.left_valid);
      expect_bit(f, front ? "WheelSpeedFRValid" : "WheelSpeedRRValid", s.right_valid);
      protocol::pack_wheel_speed(f.id, s, counter, back);
      FUZZ_CHECK(protocol::unpack_wheel_speed(back, t), "unpack_wheel_speed(pack)");
      FUZZ_CHECK(t.left_radps == s.left_radps && t.right_radps == s.right_radps &&
                     t.left_valid == s.left_valid && t.right_valid == s.right_valid,
                 "WHEEL_SPEED round trip");
      break;
    }
    case RxMsg::MotorCurrentFront:
    case RxMsg::MotorCurrentRear: {
      const bool front = f.id == protocol::kIdMotorCurrentFront;
      protocol::MotorCurrentSignals s, t;
      FUZZ_CHECK(protocol::unpack_motor_current(f, s), "unpack_motor_current");
      expect_signal(f, front ? "MotorCurrentFL" : "MotorCurrentRL", s.left_a);
      expect_signal(f, front ? "MotorCurrentFR" : "MotorCurrentRR", s.right_a);
      expect_bit(f, front ? "MotorCurrentFLValid" : "MotorCurrentRLValid", s.left_valid);
      expect_bit(f, front ? "MotorCurrentFRValid" : "MotorCurrentRRValid", s.right_valid);
      protocol::pack_motor_current(f.id, s, counter, back);
      FUZZ_CHECK(protocol::unpack_motor_current(back, t), "unpack_motor_current(pack)");
      FUZZ_CHECK(t.left_a == s.left_a && t.right_a == s.right_a && t.left_valid == s.left_valid &&
                     t.right_valid == s.right_valid,
                 "MOTOR_CURRENT round trip");
      break;
    }
    case RxMsg::GroundSpeed: {
      protocol::GroundSpeedSignals s, t;
      FUZZ_CHECK(protocol::unpack_ground_speed(f, s), "unpack_ground_speed");
      expect_signal(f, "LongSpeed", s.long_speed_mps);
      expect_bit(f, "LongSpeedValid", s.valid);
      protocol::pack_ground_speed(s, counter, back);
      FUZZ_CHECK(protocol::unpack_ground_speed(back, t), "unpack_ground_speed(pack)");
      FUZZ_CHECK(t.long_speed_mps == s.long_speed_mps && t.valid == s.valid, "GROUND_SPEED round trip");
      break;
    }
    default:
      FUZZ_CHECK(false, "accepted a frame that is no input: 0x%X", f.id);
  }
  FUZZ_CHECK(back.id == f.id && back.len == 8 && !back.extended && !back.remote && !back.fd,
             "packed frame shape");
  FUZZ_CHECK(protocol::frame_counter(back) == counter, "packed counter");
  FUZZ_CHECK(back.data[7] == ref_crc(back.id, back.data), "packed CRC");
}

/// Unpack of a frame that is not of the function's shape writes nothing.
void check_unpack_refuses(const CanFrame& f) {
  const bool shape8 = f.len == 8 && !f.extended && !f.remote && !f.fd;
  protocol::ImuSignals imu;
  imu.yaw_rate_radps = 123.0f;
  const bool got = protocol::unpack_imu(f, imu);
  FUZZ_CHECK(got == (shape8 && f.id == protocol::kIdImu), "unpack_imu shape");
  if (!got) FUZZ_CHECK(imu.yaw_rate_radps == 123.0f, "unpack_imu wrote on refusal");
  protocol::BetaMuSignals bm;
  bm.road_friction = 7.0f;
  const bool got_bm = protocol::unpack_beta_mu(f, bm);
  FUZZ_CHECK(got_bm == (shape8 && f.id == protocol::kIdBetaMu), "unpack_beta_mu shape");
  if (got_bm) {
    expect_signal(f, "BodySlipAngle", bm.body_slip_angle_rad);
    expect_signal(f, "RoadFriction", bm.road_friction);
    expect_signal(f, "VehicleSpeed", bm.vehicle_speed_mps);
  } else {
    FUZZ_CHECK(bm.road_friction == 7.0f, "unpack_beta_mu wrote on refusal");
  }
}

std::uint32_t sat_add(std::uint32_t a, std::uint64_t b) {
  const std::uint64_t s = a + b;
  return s > 0xFFFFFFFFull ? 0xFFFFFFFFu : static_cast<std::uint32_t>(s);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::string error;
  if (!betamu::canlog::read_dbc(std::string(BETAMU_SOURCE_DIR) + "/config/can/betamu.dbc", g_dbc,
                                error)) {
    std::fprintf(stderr, "fuzz_protocol: %s\n", error.c_str());
    std::abort();
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes in(data, size);
  protocol::RxCheckTable table;
  std::uint64_t t_us = 1000000;  // 1 s: room to go back
  while (in.left() > 0) {
    const std::uint8_t ctl = in.u8();
    const std::uint8_t lenb = in.u8();
    CanFrame f;
    in.fill(f.data, 8);
    const std::uint16_t dt = in.u16();
    const std::uint16_t raw_id = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
    const unsigned sel = ctl & 7u;
    f.extended = (ctl & 0x10u) != 0u;
    f.id = sel < 7u ? kIds[sel] : (f.extended ? raw_id * 8191u : raw_id & 0x7FFu);
    f.remote = (ctl & 0x20u) != 0u;
    f.fd = (ctl & 0x40u) != 0u;
    f.len = (ctl & 0x80u) != 0u ? static_cast<std::uint8_t>(lenb & 0x7Fu) : 8u;
    if (f.len > 64u) f.len = 64u;
    if ((ctl & 0x08u) != 0u) f.data[7] = protocol::frame_crc(f.id, f.data);
    if ((lenb & 0x80u) != 0u && (ctl & 0x80u) == 0u) {
      t_us = t_us > dt ? t_us - dt : 0u;  // the receive time goes back
    } else {
      t_us += dt;
    }

    check_unpack_refuses(f);
    const RxMsg msg = protocol::rx_msg_of(f.id);
    const bool input = msg != RxMsg::Count && !f.extended && !f.remote && !f.fd;
    protocol::RxCheckEntry before[protocol::kRxMsgCount];
    for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
      before[i] = table.entry(static_cast<RxMsg>(i));
    }
    const RxVerdict v = table.check(f, t_us);

    // The expected verdict and entry, from the rules of rx_check.hpp.
    RxVerdict want = RxVerdict::Accepted;
    protocol::RxCheckEntry e = input ? before[static_cast<std::uint32_t>(msg)] : protocol::RxCheckEntry{};
    const std::uint8_t counter = protocol::frame_counter(f);
    if (!input) {
      want = RxVerdict::UnknownId;
    } else if (f.len != 8u) {
      want = RxVerdict::BadDlc;
      e.dlc_failures = sat_add(e.dlc_failures, 1);
    } else if (f.data[7] != ref_crc(f.id, f.data)) {
      want = RxVerdict::BadCrc;
      e.crc_failures = sat_add(e.crc_failures, 1);
    } else if (e.seen && counter == e.last_counter) {
      want = RxVerdict::RepeatedCounter;
      e.counter_failures = sat_add(e.counter_failures, 1);
    } else {
      if (e.seen) {
        const std::uint64_t gap = t_us > e.last_accept_us ? t_us - e.last_accept_us : 0u;
        if (gap > protocol::kResyncAfterUs) {
          e.lost_frames = sat_add(e.lost_frames, (gap + 5000u) / 10000u - 1u);
        } else {
          e.lost_frames = sat_add(e.lost_frames, ((counter + 16u - e.last_counter) % 16u) - 1u);
        }
      }
      e.seen = true;
      e.last_counter = counter;
      e.last_accept_us = t_us;
      e.accepted = sat_add(e.accepted, 1);
    }
    if (want != RxVerdict::Accepted && want != RxVerdict::UnknownId) {
      e.rejected_any = true;
      e.last_reject_us = t_us;
    }
    FUZZ_CHECK(v == want, "id 0x%X len %u: verdict %d, expected %d", f.id, f.len,
               static_cast<int>(v), static_cast<int>(want));
    for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
      const protocol::RxCheckEntry& got = table.entry(static_cast<RxMsg>(i));
      const protocol::RxCheckEntry& exp = (input && i == static_cast<std::uint32_t>(msg)) ? e : before[i];
      FUZZ_CHECK(got.seen == exp.seen && got.last_accept_us == exp.last_accept_us &&
                     got.last_counter == exp.last_counter && got.accepted == exp.accepted &&
                     got.crc_failures == exp.crc_failures &&
                     got.counter_failures == exp.counter_failures &&
                     got.dlc_failures == exp.dlc_failures && got.lost_frames == exp.lost_frames &&
                     got.rejected_any == exp.rejected_any && got.last_reject_us == exp.last_reject_us,
                 "entry %u after id 0x%X (verdict %d)", i, f.id, static_cast<int>(v));
    }
    if (v == RxVerdict::Accepted) {
      check_accepted(f);
      FUZZ_CHECK(!table.stale(msg, t_us) && !table.missing(msg, t_us), "fresh frame stale");
    }
  }
  return 0;
}
