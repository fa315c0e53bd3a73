// Tests of firmware/protocol's frame table (frame_table.hpp): the receive
// filters, the expected inputs and the receive checks derive from its rows,
// so a row added to a table (here a test build's eighth row, id
// 0x140, enabled by inputs.ground_speed, 20 ms period) appears in all of them
// with no other code changed; and the production table's rows are the
// matrix's inputs in RxMsg order.
#include "betamu/protocol/frame_table.hpp"

#include <cstdint>

#include "betamu/hal/can.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/rx_check.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::protocol;
using betamu::InputsConfig;
using betamu::hal::CanFilter;

namespace {

constexpr betamu::AxleInput kAsAll = betamu::AxleInput::AsMotorCurrents;  ///< axle keys unset

constexpr std::uint32_t kIdExtra = 0x140;  // an identifier no row of the matrix uses
constexpr std::uint64_t kT0 = 1700000000000000ull;  // us

// The extra frame's codec: one signal, int16 little-endian in bytes 0..1 at
// 0.01 per bit, Valid in bit 0 of byte 6's high nibble.
bool unpack_extra(const CanFrame& f, RxSignals& out) {
  if (f.id != kIdExtra || f.len != 8u) return false;
  const auto raw = static_cast<std::int16_t>(f.data[0] | (f.data[1] << 8));
  out = RxSignals{{0.01f * static_cast<float>(raw)}, {(f.data[6] & 0x10u) != 0u}};
  return true;
}

CanFrame extra_frame(std::int16_t raw, std::uint8_t counter) {
  CanFrame f;
  f.id = kIdExtra;
  f.len = 8;
  f.data[0] = static_cast<std::uint8_t>(raw & 0xFF);
  f.data[1] = static_cast<std::uint8_t>((raw >> 8) & 0xFF);
  f.data[6] = static_cast<std::uint8_t>(0x10u | (counter & 0x0Fu));
  f.data[7] = frame_crc(f.id, f.data);
  return f;
}

// The production rows and one more: what a test build adding a frame compiles.
constexpr RxFrameRow kExtended[] = {
    kRxFrames[0], kRxFrames[1], kRxFrames[2], kRxFrames[3], kRxFrames[4], kRxFrames[5],
    kRxFrames[6],
    {"TEST_EXTRA", kIdExtra, 8, 20000, 60000, 200000, sends_ground_speed, unpack_extra,
     RxSignal::GroundSpeed, 1},
};
constexpr std::uint32_t kExtendedCount = sizeof kExtended / sizeof kExtended[0];
static_assert(kExtendedCount == kRxMsgCount + 1u, "one row more than the matrix");

bool contains(const std::uint32_t* ids, std::uint32_t n, std::uint32_t id) {
  for (std::uint32_t i = 0; i < n; ++i) {
    if (ids[i] == id) return true;
  }
  return false;
}

}  // namespace

TEST_GROUP(frame_table){};

TEST(frame_table, an_added_row_appears_in_the_receive_filters) {
  CanFilter filters[kExtendedCount];
  CHECK_TRUE(make_rx_filters(kExtended, filters));
  const CanFrame extra = extra_frame(0, 1);
  CHECK_TRUE(betamu::hal::any_filter_matches(filters, kExtendedCount, extra));
  // Every row has its exact-match filter, in row order.
  for (std::uint32_t i = 0; i < kExtendedCount; ++i) {
    UNSIGNED_LONGS_EQUAL(kExtended[i].id, filters[i].id);
    UNSIGNED_LONGS_EQUAL(0x7FFu, filters[i].mask);
    CHECK_FALSE(filters[i].extended);
  }
  // The production filters do not pass it, and pass every matrix input.
  CanFilter prod[kRxMsgCount];
  CHECK_TRUE(make_rx_filters(kRxFrames, prod));
  CHECK_FALSE(betamu::hal::any_filter_matches(prod, kRxMsgCount, extra));
  CanFrame f;
  f.len = 8;
  for (std::uint32_t id : {kIdImu, kIdSteering, kIdWheelSpeedFront, kIdWheelSpeedRear,
                           kIdMotorCurrentFront, kIdMotorCurrentRear, kIdGroundSpeed}) {
    f.id = id;
    CHECK_TRUE(betamu::hal::any_filter_matches(prod, kRxMsgCount, f));
  }
  f.id = kIdBetaMu;  // an output is never received
  CHECK_FALSE(betamu::hal::any_filter_matches(prod, kRxMsgCount, f));
}

TEST(frame_table, an_added_row_appears_in_the_expected_inputs_under_its_flag) {
  std::uint32_t ids[kExtendedCount] = {};
  const InputsConfig with{true, false, false, kAsAll, kAsAll};  // ground_speed only
  const std::uint32_t n_with = expected_rx_ids(kExtended, with, ids);
  UNSIGNED_LONGS_EQUAL(4u, n_with);  // IMU, STEERING, GROUND_SPEED, TEST_EXTRA
  CHECK_TRUE(contains(ids, n_with, kIdExtra));
  CHECK_TRUE(contains(ids, n_with, kIdGroundSpeed));
  CHECK_FALSE(contains(ids, n_with, kIdWheelSpeedFront));

  const InputsConfig without{false, true, true, kAsAll, kAsAll};  // everything but ground_speed
  const std::uint32_t n_without = expected_rx_ids(kExtended, without, ids);
  UNSIGNED_LONGS_EQUAL(6u, n_without);
  CHECK_FALSE(contains(ids, n_without, kIdExtra));
  CHECK_TRUE(contains(ids, n_without, kIdMotorCurrentRear));
}

TEST(frame_table, an_added_row_is_checked_with_its_own_timeouts) {
  RxChecks<kExtendedCount> checks(kExtended);
  const std::uint32_t i = checks.index_of(kIdExtra);
  UNSIGNED_LONGS_EQUAL(kRxMsgCount, i);  // the eighth row
  CHECK(checks.check(extra_frame(5, 1), kT0) == RxVerdict::Accepted);
  CHECK(checks.check(extra_frame(5, 1), kT0 + 1000) == RxVerdict::RepeatedCounter);
  CanFrame bad = extra_frame(5, 2);
  bad.data[7] ^= 0x01u;
  CHECK(checks.check(bad, kT0 + 2000) == RxVerdict::BadCrc);
  UNSIGNED_LONGS_EQUAL(1u, checks.entry(i).accepted);
  UNSIGNED_LONGS_EQUAL(1u, checks.entry(i).crc_failures);
  // Its 60 ms and 200 ms, not the matrix's 30 ms and 100 ms.
  CHECK_FALSE(checks.stale(i, kT0 + 60000));
  CHECK_TRUE(checks.stale(i, kT0 + 60001));
  CHECK_FALSE(checks.missing(i, kT0 + 200000));
  CHECK_TRUE(checks.missing(i, kT0 + 200001));
  // A resynchronisation counts lost frames in its 20 ms period: 300 ms gap,
  // round(300 / 20) - 1 = 14.
  CHECK(checks.check(extra_frame(5, 2), kT0 + 300000) == RxVerdict::Accepted);
  UNSIGNED_LONGS_EQUAL(14u, checks.entry(i).lost_frames);
  // Its unpack function is the row's.
  RxSignals s;
  CHECK_TRUE(checks.row(i).unpack(extra_frame(-250, 3), s));
  CHECK(s.value[0] == 0.01f * -250.0f);
  CHECK_TRUE(s.valid[0]);
  // The production checks do not know it.
  RxCheckTable prod;
  CHECK(prod.check(extra_frame(5, 1), kT0) == RxVerdict::UnknownId);
  for (std::uint32_t k = 0; k < kRxMsgCount; ++k) {
    UNSIGNED_LONGS_EQUAL(0u, prod.entry(k).accepted);
  }
}

TEST(frame_table, the_production_rows_are_the_matrix_inputs_in_rxmsg_order) {
  const std::uint32_t ids[] = {kIdImu,           kIdSteering,          kIdWheelSpeedFront,
                               kIdWheelSpeedRear, kIdMotorCurrentFront, kIdMotorCurrentRear,
                               kIdGroundSpeed};
  UNSIGNED_LONGS_EQUAL(sizeof ids / sizeof ids[0], kRxMsgCount);
  std::uint32_t slots = 0;
  for (std::uint32_t i = 0; i < kRxMsgCount; ++i) {
    const RxFrameRow& r = kRxFrames[i];
    UNSIGNED_LONGS_EQUAL(ids[i], r.id);
    UNSIGNED_LONGS_EQUAL(ids[i], rx_id_of(static_cast<RxMsg>(i)));
    UNSIGNED_LONGS_EQUAL(8u, r.dlc);
    UNSIGNED_LONGS_EQUAL(10000u, r.period_us);
    UNSIGNED_LONGS_EQUAL(30000u, r.stale_after_us);
    UNSIGNED_LONGS_EQUAL(100000u, r.missing_after_us);
    CHECK(r.unpack != nullptr);
    // Signal slots: consecutive, each input signal exactly once.
    UNSIGNED_LONGS_EQUAL(slots, static_cast<std::uint32_t>(r.first_signal));
    slots += r.signal_count;
  }
  UNSIGNED_LONGS_EQUAL(kRxSignalCount, slots);
  // The enabling flags: IMU and steering always; the others by inputs.*.
  const InputsConfig none{false, false, false, kAsAll, kAsAll};
  const InputsConfig all{true, true, true, kAsAll, kAsAll};
  for (std::uint32_t i = 0; i < kRxMsgCount; ++i) {
    CHECK_TRUE(rx_expected(kRxFrames[i], all));
    CHECK_EQUAL(i < 2u, rx_expected(kRxFrames[i], none));
  }
  CHECK_TRUE(rx_expected(kRxFrames[2], InputsConfig{false, true, false, kAsAll, kAsAll}));   // wheel_speeds
  CHECK_FALSE(rx_expected(kRxFrames[4], InputsConfig{false, true, false, kAsAll, kAsAll}));  // motor_currents
  CHECK_TRUE(rx_expected(kRxFrames[5], InputsConfig{false, false, true, kAsAll, kAsAll}));
  CHECK_TRUE(rx_expected(kRxFrames[6], InputsConfig{true, false, false, kAsAll, kAsAll}));   // ground_speed
  // A two-motor car: inputs.motor_currents_front / _rear override
  // inputs.motor_currents per axle (MOTOR_CURRENT_FRONT is row 4, _REAR row 5).
  const InputsConfig front_only{false, true, true, betamu::AxleInput::AsMotorCurrents,
                                betamu::AxleInput::NotSent};
  CHECK_TRUE(rx_expected(kRxFrames[4], front_only));
  CHECK_FALSE(rx_expected(kRxFrames[5], front_only));
  const InputsConfig rear_only{false, true, false, betamu::AxleInput::NotSent, betamu::AxleInput::Sent};
  CHECK_FALSE(rx_expected(kRxFrames[4], rear_only));
  CHECK_TRUE(rx_expected(kRxFrames[5], rear_only));
}

TEST(frame_table, the_output_rows_are_the_three_per_tick_frames_and_the_info_frame) {
  UNSIGNED_LONGS_EQUAL(4u, kTxFrameCount);
  UNSIGNED_LONGS_EQUAL(3u, tx_frames_per_tick());
  UNSIGNED_LONGS_EQUAL(kIdBetaMu, kTxFrames[0].id);
  UNSIGNED_LONGS_EQUAL(kIdObserverState, kTxFrames[1].id);
  UNSIGNED_LONGS_EQUAL(kIdBetamuInfo, kTxFrames[2].id);
  CHECK_FALSE(kTxFrames[2].every_tick);
  UNSIGNED_LONGS_EQUAL(kIdFrictionDetail, kTxFrames[3].id);
  for (const TxFrameRow& r : kTxFrames) {
    UNSIGNED_LONGS_EQUAL(8u, r.dlc);
    // No output identifier is an input.
    UNSIGNED_LONGS_EQUAL(kRxMsgCount, rx_index_of(kRxFrames, kRxMsgCount, r.id));
  }
}
