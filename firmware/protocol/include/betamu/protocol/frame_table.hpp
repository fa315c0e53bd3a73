// The CAN matrix's frames as one declarative table (docs/can-protocol.md,
// "The frame table"): one row per input frame (identifier, length, period,
// stale and missing timeouts, the inputs.* flag that enables it, the unpack
// function and the signal slots it fills) and one row per output frame. The
// receive filters, the expected inputs, the receive checks and the control
// task's accept and refresh all derive from these rows; config/can/betamu.dbc
// stays the hand-kept vehicle contract and tests/firmware/protocol checks it
// against the table (identifier, DLC and cycle time of every row; every DBC
// message in the table).
//
// Adding an input frame: a row in kRxFrames (and its name in RxMsg, in the
// same order: a static_assert below checks it), its signals in RxSignal, its
// codec (pack, unpack, an RxUnpackFn adapter) and its BO_ in the DBC.
//
// constexpr, no heap, no RTTI: usable on the ECU.
#pragma once

#include <cstddef>
#include <cstdint>

#include "betamu/hal/can.hpp"
#include "betamu/params.hpp"
#include "betamu/protocol/can_matrix.hpp"

namespace betamu::protocol {

/// The input frames, in the table's order (kRxFrames[i] is RxMsg i).
enum class RxMsg : std::uint8_t {
  Imu = 0,
  Steering,
  WheelSpeedFront,
  WheelSpeedRear,
  MotorCurrentFront,
  MotorCurrentRear,
  GroundSpeed,
  Count
};

/// The input signals: one sample slot each in the control task. A frame's
/// signals are consecutive slots (first_signal .. first_signal + signal_count).
enum class RxSignal : std::uint8_t {
  YawRate = 0,         ///< IMU YawRate, rad/s
  LatAccel,            ///< IMU LatAccel, m/s^2
  LongAccel,           ///< IMU LongAccel, m/s^2
  SteeringWheelAngle,  ///< STEERING SteeringWheelAngle, rad
  WheelSpeedFL,        ///< WHEEL_SPEED_FRONT left, rad/s
  WheelSpeedFR,        ///< WHEEL_SPEED_FRONT right, rad/s
  WheelSpeedRL,        ///< WHEEL_SPEED_REAR left, rad/s
  WheelSpeedRR,        ///< WHEEL_SPEED_REAR right, rad/s
  MotorCurrentFL,      ///< MOTOR_CURRENT_FRONT left, A
  MotorCurrentFR,      ///< MOTOR_CURRENT_FRONT right, A
  MotorCurrentRL,      ///< MOTOR_CURRENT_REAR left, A
  MotorCurrentRR,      ///< MOTOR_CURRENT_REAR right, A
  GroundSpeed,         ///< GROUND_SPEED LongSpeed, m/s
  Count
};
inline constexpr std::uint32_t kRxSignalCount = static_cast<std::uint32_t>(RxSignal::Count);

/// Most signals one input frame carries into the control task (the IMU's three).
inline constexpr std::uint32_t kMaxSignalsPerFrame = 3;

/// One frame's decoded signals, in its slot order: physical values (SI units)
/// and their Valid bits.
struct RxSignals {
  float value[kMaxSignalsPerFrame] = {};
  bool valid[kMaxSignalsPerFrame] = {};
};

/// Decodes a frame of the row's identifier into its signals; false (out
/// untouched) for a frame the codec refuses (wrong id or length).
using RxUnpackFn = bool (*)(const CanFrame& frame, RxSignals& out);

/// Whether a vehicle's inputs.* keys enable a frame.
using InputFlagFn = bool (*)(const InputsConfig& inputs);
constexpr bool sends_wheel_speeds(const InputsConfig& in) { return in.wheel_speeds; }
constexpr bool sends_ground_speed(const InputsConfig& in) { return in.ground_speed; }
/// inputs.motor_currents_front (default inputs.motor_currents).
constexpr bool sends_motor_currents_front(const InputsConfig& in) { return motor_currents_sent(in, 0); }
/// inputs.motor_currents_rear (default inputs.motor_currents).
constexpr bool sends_motor_currents_rear(const InputsConfig& in) { return motor_currents_sent(in, 1); }

/// One input frame of the matrix.
struct RxFrameRow {
  const char* name;                 ///< the DBC's message name
  std::uint32_t id;                 ///< 11-bit identifier
  std::uint8_t dlc;                 ///< length, bytes
  std::uint64_t period_us;          ///< send period, us (the DBC's GenMsgCycleTime)
  std::uint64_t stale_after_us;     ///< stale: no accepted frame for longer, us
  std::uint64_t missing_after_us;   ///< missing: no accepted frame for longer (or never), us
  InputFlagFn enabled_by;           ///< whether the inputs.* keys enable it; null: always expected
  RxUnpackFn unpack;                ///< codec adapter
  RxSignal first_signal;            ///< its first sample slot
  std::uint8_t signal_count;        ///< its number of slots (<= kMaxSignalsPerFrame)
};

/// One output frame of the matrix.
struct TxFrameRow {
  const char* name;         ///< the DBC's message name
  std::uint32_t id;         ///< 11-bit identifier
  std::uint8_t dlc;         ///< length, bytes
  std::uint64_t period_us;  ///< nominal send period, us (the DBC's GenMsgCycleTime)
  bool every_tick;          ///< sent every control period, in table order (else: at its own
                            ///< period_us of tick time, after the every-tick frames)
};

// Codec adapters (can_matrix.cpp): the unpack_* functions as RxUnpackFn.
bool unpack_imu_signals(const CanFrame& frame, RxSignals& out);
bool unpack_steering_signals(const CanFrame& frame, RxSignals& out);
bool unpack_wheel_speed_signals(const CanFrame& frame, RxSignals& out);
bool unpack_motor_current_signals(const CanFrame& frame, RxSignals& out);
bool unpack_ground_speed_signals(const CanFrame& frame, RxSignals& out);

/// Every input frame is sent every 10 ms (the matrix's period).
inline constexpr std::uint64_t kRxPeriodUs = kSendPeriodUs;
/// Stale after 30 ms: three periods without an accepted frame (the matrix).
inline constexpr std::uint64_t kStaleAfterUs = 30000;
/// Missing after 100 ms (or never seen): ten periods (the matrix).
inline constexpr std::uint64_t kMissingAfterUs = 100000;

/// The input frames (docs/can-protocol.md).
inline constexpr RxFrameRow kRxFrames[] = {
    {"IMU", kIdImu, kDlc, kRxPeriodUs, kStaleAfterUs, kMissingAfterUs, nullptr,
     unpack_imu_signals, RxSignal::YawRate, 3},
    {"STEERING", kIdSteering, kDlc, kRxPeriodUs, kStaleAfterUs, kMissingAfterUs, nullptr,
     unpack_steering_signals, RxSignal::SteeringWheelAngle, 1},
    {"WHEEL_SPEED_FRONT", kIdWheelSpeedFront, kDlc, kRxPeriodUs, kStaleAfterUs, kMissingAfterUs,
     sends_wheel_speeds, unpack_wheel_speed_signals, RxSignal::WheelSpeedFL, 2},
    {"WHEEL_SPEED_REAR", kIdWheelSpeedRear, kDlc, kRxPeriodUs, kStaleAfterUs, kMissingAfterUs,
     sends_wheel_speeds, unpack_wheel_speed_signals, RxSignal::WheelSpeedRL, 2},
    {"MOTOR_CURRENT_FRONT", kIdMotorCurrentFront, kDlc, kRxPeriodUs, kStaleAfterUs,
     kMissingAfterUs, sends_motor_currents_front, unpack_motor_current_signals,
     RxSignal::MotorCurrentFL, 2},
    {"MOTOR_CURRENT_REAR", kIdMotorCurrentRear, kDlc, kRxPeriodUs, kStaleAfterUs,
     kMissingAfterUs, sends_motor_currents_rear, unpack_motor_current_signals,
     RxSignal::MotorCurrentRL, 2},
    {"GROUND_SPEED", kIdGroundSpeed, kDlc, kRxPeriodUs, kStaleAfterUs, kMissingAfterUs,
     sends_ground_speed, unpack_ground_speed_signals, RxSignal::GroundSpeed, 1},
};
inline constexpr std::uint32_t kRxMsgCount =
    static_cast<std::uint32_t>(sizeof kRxFrames / sizeof kRxFrames[0]);
static_assert(kRxMsgCount == static_cast<std::uint32_t>(RxMsg::Count),
              "RxMsg names the rows of kRxFrames, one each, in order");

/// The control task's nominal period, us: the DBC's cycle time of the
/// frames it sends every tick (the configured period may differ).
inline constexpr std::uint64_t kTxNominalPeriodUs = 10000;

/// The output frames: the three the control task sends every tick, in this
/// order, and the identity frame BETAMU_INFO, which the task sends after them
/// at the first tick and then once a second of tick time.
inline constexpr TxFrameRow kTxFrames[] = {
    {"BETA_MU", kIdBetaMu, kDlc, kTxNominalPeriodUs, true},
    {"OBSERVER_STATE", kIdObserverState, kDlc, kTxNominalPeriodUs, true},
    {"BETAMU_INFO", kIdBetamuInfo, kDlc, 1000000, false},
    {"FRICTION_DETAIL", kIdFrictionDetail, kDlc, kTxNominalPeriodUs, true},
};
inline constexpr std::uint32_t kTxFrameCount =
    static_cast<std::uint32_t>(sizeof kTxFrames / sizeof kTxFrames[0]);

/// The output row of identifier id (the table's first row when there is none:
/// callers use it on identifiers of the table, a static_assert checks them).
constexpr const TxFrameRow& tx_row(std::uint32_t id) {
  for (const TxFrameRow& r : kTxFrames) {
    if (r.id == id) return r;
  }
  return kTxFrames[0];
}

/// The number of output rows sent every tick.
constexpr std::uint32_t tx_frames_per_tick() {
  std::uint32_t n = 0;
  for (const TxFrameRow& r : kTxFrames) n += r.every_tick ? 1u : 0u;
  return n;
}

// ------------------------------------------------------------ derived from rows

/// The row is configured on this vehicle (its inputs.* flag set, or none).
constexpr bool rx_expected(const RxFrameRow& row, const InputsConfig& inputs) {
  return row.enabled_by == nullptr || row.enabled_by(inputs);
}

/// Index of id among rows[0..n), or n when it is none of them.
constexpr std::uint32_t rx_index_of(const RxFrameRow* rows, std::uint32_t n, std::uint32_t id) {
  for (std::uint32_t i = 0; i < n; ++i) {
    if (rows[i].id == id) return i;
  }
  return n;
}

/// Exact-match receive filters for every row (kernel CAN_RAW_FILTER, bxCAN
/// filter banks). False (nothing written) when a row's id does not fit 11
/// bits or there are more rows than hal::kCanMaxFilters.
template <std::size_t N>
constexpr bool make_rx_filters(const RxFrameRow (&rows)[N], hal::CanFilter (&out)[N]) {
  std::uint32_t ids[N] = {};
  for (std::size_t i = 0; i < N; ++i) ids[i] = rows[i].id;
  return hal::make_standard_id_filters(ids, N, out);
}

/// Writes the ids of the rows expected under inputs to out (room for N);
/// returns how many.
template <std::size_t N>
constexpr std::uint32_t expected_rx_ids(const RxFrameRow (&rows)[N], const InputsConfig& inputs,
                                        std::uint32_t (&out)[N]) {
  std::uint32_t n = 0;
  for (std::size_t i = 0; i < N; ++i) {
    if (rx_expected(rows[i], inputs)) out[n++] = rows[i].id;
  }
  return n;
}

}  // namespace betamu::protocol
