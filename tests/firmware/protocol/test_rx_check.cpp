// Tests of firmware/protocol's receive checks against the rules of
// docs/can-matrix.md ("Protection on every frame"): DLC, CRC,
// repeated counter, counter jumps and wrap, resynchronisation after a gap,
// stale and missing boundaries, recent rejections.
#include "betamu/protocol/rx_check.hpp"

#include <cstdint>

#include "betamu/protocol/can_matrix.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::protocol;

namespace {

constexpr std::uint64_t kT0 = 1700000000000000ull;  // us
constexpr std::uint64_t kMs = 1000u;                 // us

CanFrame imu_frame(std::uint8_t counter) {
  ImuSignals s;
  s.yaw_rate_radps = 0.1f;
  s.yaw_rate_valid = true;
  CanFrame f;
  pack_imu(s, counter, f);
  return f;
}

CanFrame steering_frame(std::uint8_t counter) {
  SteeringSignals s;
  s.angle_rad = 0.2f;
  s.angle_valid = true;
  CanFrame f;
  pack_steering(s, counter, f);
  return f;
}

}  // namespace

TEST_GROUP(rx_ids){};

TEST(rx_ids, every_input_frame_maps_both_ways) {
  const std::uint32_t ids[] = {0x100, 0x101, 0x110, 0x111, 0x120, 0x121, 0x130};
  for (std::uint32_t i = 0; i < kRxMsgCount; ++i) {
    UNSIGNED_LONGS_EQUAL(ids[i], rx_id_of(static_cast<RxMsg>(i)));
    LONGS_EQUAL(i, static_cast<int>(rx_msg_of(ids[i])));
  }
  LONGS_EQUAL(static_cast<int>(RxMsg::Count), static_cast<int>(rx_msg_of(0x200)));
  LONGS_EQUAL(static_cast<int>(RxMsg::Count), static_cast<int>(rx_msg_of(0x201)));
  LONGS_EQUAL(static_cast<int>(RxMsg::Count), static_cast<int>(rx_msg_of(0x102)));
  UNSIGNED_LONGS_EQUAL(0u, rx_id_of(RxMsg::Count));
}

TEST_GROUP(rx_check) {
  RxCheckTable t;
};

TEST(rx_check, good_frame_is_accepted_and_recorded) {
  LONGS_EQUAL(static_cast<int>(RxVerdict::Accepted),
              static_cast<int>(t.check(imu_frame(5), kT0)));
  const RxCheckEntry& e = t.entry(RxMsg::Imu);
  CHECK_TRUE(e.seen);
  CHECK(e.last_accept_us == kT0);
  UNSIGNED_LONGS_EQUAL(5u, e.last_counter);
  UNSIGNED_LONGS_EQUAL(1u, e.accepted);
  UNSIGNED_LONGS_EQUAL(0u, e.lost_frames);
  CHECK_FALSE(e.rejected_any);
  // The first frame may carry any counter; other entries are untouched.
  CHECK_FALSE(t.entry(RxMsg::Steering).seen);
  LONGS_EQUAL(static_cast<int>(RxVerdict::Accepted),
              static_cast<int>(t.check(steering_frame(0), kT0)));
  UNSIGNED_LONGS_EQUAL(0u, t.entry(RxMsg::Steering).last_counter);
}

TEST(rx_check, wrong_dlc_is_rejected) {
  CanFrame f = imu_frame(1);
  f.len = 7;
  LONGS_EQUAL(static_cast<int>(RxVerdict::BadDlc), static_cast<int>(t.check(f, kT0)));
  f.len = 0;
  LONGS_EQUAL(static_cast<int>(RxVerdict::BadDlc), static_cast<int>(t.check(f, kT0 + kMs)));
  const RxCheckEntry& e = t.entry(RxMsg::Imu);
  CHECK_FALSE(e.seen);
  UNSIGNED_LONGS_EQUAL(2u, e.dlc_failures);
  UNSIGNED_LONGS_EQUAL(0u, e.accepted);
  CHECK_TRUE(e.rejected_any);
  CHECK(e.last_reject_us == kT0 + kMs);
}

TEST(rx_check, bad_crc_is_rejected_for_any_flipped_bit) {
  const CanFrame good = imu_frame(1);
  std::uint32_t rejected = 0;
  for (int byte = 0; byte < 8; ++byte) {
    for (int b = 0; b < 8; ++b) {
      CanFrame f = good;
      f.data[byte] = static_cast<std::uint8_t>(f.data[byte] ^ (1u << b));
      if (t.check(f, kT0) == RxVerdict::BadCrc) ++rejected;
    }
  }
  UNSIGNED_LONGS_EQUAL(64u, rejected);  // CRC-8 detects every single-bit error
  UNSIGNED_LONGS_EQUAL(64u, t.entry(RxMsg::Imu).crc_failures);
  CHECK_FALSE(t.entry(RxMsg::Imu).seen);
  // The CRC covers the id: an IMU payload under the steering id is rejected.
  CanFrame f = good;
  f.id = kIdSteering;
  LONGS_EQUAL(static_cast<int>(RxVerdict::BadCrc), static_cast<int>(t.check(f, kT0)));
  LONGS_EQUAL(static_cast<int>(RxVerdict::Accepted), static_cast<int>(t.check(good, kT0)));
}

TEST(rx_check, repeated_counter_is_rejected) {
  CHECK(t.check(imu_frame(3), kT0) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(3), kT0 + 10 * kMs) == RxVerdict::RepeatedCounter);
  CHECK(t.check(imu_frame(3), kT0 + 20 * kMs) == RxVerdict::RepeatedCounter);
  const RxCheckEntry& e = t.entry(RxMsg::Imu);
  UNSIGNED_LONGS_EQUAL(2u, e.counter_failures);
  UNSIGNED_LONGS_EQUAL(1u, e.accepted);
  CHECK(e.last_accept_us == kT0);  // rejected frames do not refresh liveness
  CHECK(t.check(imu_frame(4), kT0 + 30 * kMs) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(0u, e.lost_frames);
}

TEST(rx_check, counter_jump_is_accepted_and_counts_lost_frames) {
  CHECK(t.check(imu_frame(2), kT0) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(3), kT0 + 10 * kMs) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(0u, t.entry(RxMsg::Imu).lost_frames);
  CHECK(t.check(imu_frame(6), kT0 + 40 * kMs) == RxVerdict::Accepted);  // 4, 5 lost
  UNSIGNED_LONGS_EQUAL(2u, t.entry(RxMsg::Imu).lost_frames);
  CHECK(t.check(imu_frame(5), kT0 + 50 * kMs) == RxVerdict::Accepted);  // step 15: 14 lost
  UNSIGNED_LONGS_EQUAL(16u, t.entry(RxMsg::Imu).lost_frames);
  UNSIGNED_LONGS_EQUAL(4u, t.entry(RxMsg::Imu).accepted);
}

TEST(rx_check, counter_wraps_from_15_to_0) {
  CHECK(t.check(imu_frame(14), kT0) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(15), kT0 + 10 * kMs) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(0), kT0 + 20 * kMs) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(1), kT0 + 30 * kMs) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(0u, t.entry(RxMsg::Imu).lost_frames);
  // 1 -> 15 -> 2 over the wrap: 13 then 2 lost.
  CHECK(t.check(imu_frame(15), kT0 + 40 * kMs) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(13u, t.entry(RxMsg::Imu).lost_frames);
  CHECK(t.check(imu_frame(2), kT0 + 50 * kMs) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(15u, t.entry(RxMsg::Imu).lost_frames);
}

TEST(rx_check, resynchronisation_after_a_gap_over_100_ms) {
  CHECK(t.check(imu_frame(7), kT0) == RxVerdict::Accepted);
  // 250 ms later, counter 8 (a step of 1): the counter cannot tell; the gap
  // counts: round(250 / 10) - 1 = 24 lost.
  CHECK(t.check(imu_frame(8), kT0 + 250 * kMs) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(24u, t.entry(RxMsg::Imu).lost_frames);
  // Rounding: 104.999 ms -> 10 - 1 = 9; 105 ms -> round(10.5) = 11 - 1 = 10.
  const std::uint64_t t1 = kT0 + 250 * kMs;
  CHECK(t.check(imu_frame(3), t1 + 104999) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(24u + 9u, t.entry(RxMsg::Imu).lost_frames);
  const std::uint64_t t2 = t1 + 104999;
  CHECK(t.check(imu_frame(9), t2 + 105000) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(24u + 9u + 10u, t.entry(RxMsg::Imu).lost_frames);
}

TEST(rx_check, gap_boundary_exactly_100_ms_uses_the_counter) {
  CHECK(t.check(imu_frame(0), kT0) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(1), kT0 + 100000) == RxVerdict::Accepted);  // exactly 100 ms
  UNSIGNED_LONGS_EQUAL(0u, t.entry(RxMsg::Imu).lost_frames);         // counter step 1
  CHECK(t.check(imu_frame(2), kT0 + 200001) == RxVerdict::Accepted);  // 100.001 ms
  UNSIGNED_LONGS_EQUAL(9u, t.entry(RxMsg::Imu).lost_frames);          // round(10.0001) - 1
}

TEST(rx_check, lost_frames_split_counter_detected_and_gap_estimated) {
  // Counter jump 0 -> 3 within 30 ms: 2 lost, counter-detected. Then a
  // 124 ms stall with counter step 1: round(124 / 10) - 1 = 11 lost,
  // gap-estimated. The total is their sum.
  CHECK(t.check(imu_frame(0), kT0) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(3), kT0 + 30 * kMs) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(4), kT0 + 154 * kMs) == RxVerdict::Accepted);
  const RxCheckEntry& e = t.entry(RxMsg::Imu);
  UNSIGNED_LONGS_EQUAL(2u, e.lost_counter);
  UNSIGNED_LONGS_EQUAL(11u, e.lost_gap);
  UNSIGNED_LONGS_EQUAL(13u, e.lost_frames);
}

TEST(rx_check, repeated_counter_is_rejected_even_after_a_gap) {
  CHECK(t.check(imu_frame(9), kT0) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(9), kT0 + 500 * kMs) == RxVerdict::RepeatedCounter);
  CHECK(t.check(imu_frame(9), kT0 + 5000 * kMs) == RxVerdict::RepeatedCounter);
  CHECK_TRUE(t.missing(RxMsg::Imu, kT0 + 5000 * kMs));  // a stuck sender never gets in
  UNSIGNED_LONGS_EQUAL(0u, t.entry(RxMsg::Imu).lost_frames);
  CHECK(t.check(imu_frame(10), kT0 + 5010 * kMs) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(500u, t.entry(RxMsg::Imu).lost_frames);  // round(5010/10) - 1
}

TEST(rx_check, stale_and_missing_boundaries) {
  CHECK_TRUE(t.stale(RxMsg::Imu, kT0));  // never seen
  CHECK_TRUE(t.missing(RxMsg::Imu, kT0));
  CHECK_TRUE(t.missing(RxMsg::Imu, 0));
  CHECK(t.check(imu_frame(0), kT0) == RxVerdict::Accepted);
  CHECK_FALSE(t.stale(RxMsg::Imu, kT0));
  CHECK_FALSE(t.stale(RxMsg::Imu, kT0 + 30000));  // exactly 30 ms: not yet stale
  CHECK_TRUE(t.stale(RxMsg::Imu, kT0 + 30001));
  CHECK_FALSE(t.missing(RxMsg::Imu, kT0 + 30001));
  CHECK_FALSE(t.missing(RxMsg::Imu, kT0 + 100000));  // exactly 100 ms: not yet missing
  CHECK_TRUE(t.missing(RxMsg::Imu, kT0 + 100001));
  CHECK_TRUE(t.stale(RxMsg::Imu, kT0 + 100001));
  // Other inputs are still never seen.
  CHECK_TRUE(t.missing(RxMsg::GroundSpeed, kT0));
  // A new accepted frame refreshes liveness.
  CHECK(t.check(imu_frame(1), kT0 + 100001) == RxVerdict::Accepted);
  CHECK_FALSE(t.stale(RxMsg::Imu, kT0 + 130001));
  CHECK_TRUE(t.stale(RxMsg::Imu, kT0 + 130002));
}

TEST(rx_check, rejected_recently_lasts_100_ms) {
  CHECK_FALSE(t.rejected_recently(RxMsg::Imu, kT0));
  CanFrame f = imu_frame(1);
  f.data[7] = static_cast<std::uint8_t>(f.data[7] ^ 0xFFu);
  CHECK(t.check(f, kT0) == RxVerdict::BadCrc);
  CHECK_TRUE(t.rejected_recently(RxMsg::Imu, kT0));
  CHECK_TRUE(t.rejected_recently(RxMsg::Imu, kT0 + 100000));
  CHECK_FALSE(t.rejected_recently(RxMsg::Imu, kT0 + 100001));
  CHECK_FALSE(t.rejected_recently(RxMsg::Steering, kT0));
}

TEST(rx_check, unknown_ids_and_other_kinds_change_nothing) {
  CanFrame f = imu_frame(1);
  f.id = 0x200;
  CHECK(t.check(f, kT0) == RxVerdict::UnknownId);
  f = imu_frame(1);
  f.extended = true;
  CHECK(t.check(f, kT0) == RxVerdict::UnknownId);
  f = imu_frame(1);
  f.remote = true;
  CHECK(t.check(f, kT0) == RxVerdict::UnknownId);
  f = imu_frame(1);
  f.fd = true;
  CHECK(t.check(f, kT0) == RxVerdict::UnknownId);
  for (std::uint32_t i = 0; i < kRxMsgCount; ++i) {
    const RxCheckEntry& e = t.entry(static_cast<RxMsg>(i));
    CHECK_FALSE(e.seen);
    CHECK_FALSE(e.rejected_any);
    UNSIGNED_LONGS_EQUAL(0u, e.accepted);
  }
  // Out-of-range message: a never-seen entry, always missing.
  CHECK_FALSE(t.entry(RxMsg::Count).seen);
  CHECK_TRUE(t.missing(RxMsg::Count, kT0));
}

TEST(rx_check, every_input_id_is_checked) {
  std::uint64_t now = kT0;
  for (std::uint32_t i = 0; i < kRxMsgCount; ++i) {
    const std::uint32_t id = rx_id_of(static_cast<RxMsg>(i));
    CanFrame f;
    f.id = id;
    f.len = 8;
    f.data[6] = 0x04;
    f.data[7] = frame_crc(id, f.data);
    CHECK(t.check(f, now) == RxVerdict::Accepted);
    CHECK(t.check(f, now + 1) == RxVerdict::RepeatedCounter);
    f.data[7] = static_cast<std::uint8_t>(f.data[7] + 1u);
    CHECK(t.check(f, now + 2) == RxVerdict::BadCrc);
    UNSIGNED_LONGS_EQUAL(1u, t.entry(static_cast<RxMsg>(i)).accepted);
    now += 10 * kMs;
  }
}

// A tick earlier than the last accepted frame: the time base cannot be
// trusted for this input, which is missing (and stale), however long the
// tick time stays behind; never fresh.
TEST(rx_check, a_receive_time_later_than_the_tick_is_missing_not_fresh) {
  CHECK(t.check(imu_frame(0), kT0) == RxVerdict::Accepted);
  CHECK_FALSE(t.missing(RxMsg::Imu, kT0));
  CHECK_TRUE(t.stale(RxMsg::Imu, kT0 - 1));
  CHECK_TRUE(t.missing(RxMsg::Imu, kT0 - 1));
  CHECK_TRUE(t.missing(RxMsg::Imu, kT0 - 1000000 * kMs));
  CHECK_TRUE(t.missing(RxMsg::Imu, 0));
  // Time catching up with the frame makes it fresh again (elapsed 0).
  CHECK_FALSE(t.missing(RxMsg::Imu, kT0));
}

TEST(rx_check, time_going_backwards_and_reset) {
  CHECK(t.check(imu_frame(0), kT0) == RxVerdict::Accepted);
  // An earlier receive time: elapsed 0, the counter decides.
  CHECK(t.check(imu_frame(2), kT0 - 50 * kMs) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(1u, t.entry(RxMsg::Imu).lost_frames);
  t.reset();
  CHECK_FALSE(t.entry(RxMsg::Imu).seen);
  UNSIGNED_LONGS_EQUAL(0u, t.entry(RxMsg::Imu).accepted);
  CHECK(t.check(imu_frame(2), kT0) == RxVerdict::Accepted);  // same counter fine after reset
}

TEST(rx_check, huge_gap_saturates_the_lost_count) {
  CHECK(t.check(imu_frame(0), 0) == RxVerdict::Accepted);
  CHECK(t.check(imu_frame(1), 0xFFFFFFFFFFFFFFF0ull) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(0xFFFFFFFFu, t.entry(RxMsg::Imu).lost_frames);
  CHECK(t.check(imu_frame(3), 0xFFFFFFFFFFFFFFF1ull) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(0xFFFFFFFFu, t.entry(RxMsg::Imu).lost_frames);
}
