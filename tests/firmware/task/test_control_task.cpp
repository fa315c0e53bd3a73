// Unit tests of the control task (firmware/task) with hand-made frames: the
// status rows of the CAN matrix (docs/can-protocol.md) in time, the published frames'
// counters and CRC, the receive checks in front, overruns and CAN faults.
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "betamu/default_vehicle.hpp"
#include "betamu/params_hash.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/task/sw_version.hpp"
#include "betamu/task/control_task.hpp"
#include "task_harness.hpp"

#include <CppUTest/TestHarness.h>

using namespace task_test;
using betamu::Params;
using betamu::protocol::RxMsg;

namespace {
unsigned idx(RxMsg m) { return static_cast<unsigned>(m); }

/// Runs until every input has been present for a while.
void settle(Harness& h) { h.run(30); }
}  // namespace

TEST_GROUP(control_task){};

TEST(control_task, first_tick_publishes_all_three_frames_with_beta_invalid_and_code_1) {
  Harness h(betamu::default_params());
  h.step();  // tick 0: nothing received yet
  // The three every-tick frames, then BETAMU_INFO (the first tick's identity).
  UNSIGNED_LONGS_EQUAL(4, h.sink.sent.size());
  UNSIGNED_LONGS_EQUAL(protocol::kIdBetaMu, h.sink.sent[0].id);
  UNSIGNED_LONGS_EQUAL(protocol::kIdObserverState, h.sink.sent[1].id);
  UNSIGNED_LONGS_EQUAL(protocol::kIdFrictionDetail, h.sink.sent[2].id);
  UNSIGNED_LONGS_EQUAL(protocol::kIdBetamuInfo, h.sink.sent[3].id);
  for (const CanFrame& f : h.sink.sent) UNSIGNED_LONGS_EQUAL(8, f.len);
  protocol::BetaMuSignals bm;
  protocol::ObserverStateSignals os;
  protocol::FrictionDetailSignals fd;
  CHECK_TRUE(protocol::unpack_beta_mu(h.sink.sent[0], bm));
  CHECK_TRUE(protocol::unpack_observer_state(h.sink.sent[1], os));
  CHECK_TRUE(protocol::unpack_friction_detail(h.sink.sent[2], fd));
  CHECK_FALSE(bm.status.flags.beta_valid);
  CHECK_TRUE(bm.status.flags.degraded);
  UNSIGNED_LONGS_EQUAL(1, os.fault_code);
  DOUBLES_EQUAL(0.9, bm.road_friction, 0.0005);  // mu_default until identified
  // Nothing known yet (the matrix's values for that case): no lower bound,
  // MuUncertainty 2.000, CorneringScale 1.000, no evidence, nothing held.
  CHECK_FALSE(fd.status.flags.lower_bound_valid);
  DOUBLES_EQUAL(2.0, fd.mu_uncertainty, 0.0005);
  DOUBLES_EQUAL(1.0, fd.cornering_scale, 0.0005);
  CHECK_FALSE(fd.status.flags.mu_from_longitudinal);
  CHECK_FALSE(fd.status.flags.mu_from_lateral);
  CHECK_FALSE(fd.status.flags.mu_held);
}

// FRICTION_DETAIL says what the estimator's outputs (after the task's guard)
// say, every tick, within half a raw step; MuHeld only under MuIdentified.
// LowerBoundValid is 0 on the first tick and 1 once the vehicle has moved
// (the feed drives straight at 20 m/s from the first frame).
TEST(control_task, friction_detail_carries_the_estimator_outputs_every_tick) {
  Harness h(betamu::default_params());
  bool lower_bound_seen = false;
  for (int k = 0; k < 100; ++k) {
    h.step();
    const auto& r = h.task.last();
    const std::size_t first = h.sink.sent.size() - r.frame_count;  // this tick's frames
    const CanFrame& f = h.sink.sent[first + 2];
    UNSIGNED_LONGS_EQUAL(protocol::kIdFrictionDetail, f.id);
    protocol::FrictionDetailSignals fd;
    CHECK_TRUE(protocol::unpack_friction_detail(f, fd));
    DOUBLES_EQUAL(r.outputs.mu_lower_bound, fd.mu_lower_bound, 0.5001e-3);
    DOUBLES_EQUAL(r.outputs.mu_uncertainty, fd.mu_uncertainty, 0.5001e-3);
    DOUBLES_EQUAL(r.outputs.cornering_scale, fd.cornering_scale, 0.5001e-3);
    CHECK_EQUAL(r.outputs.status.flags.lower_bound_valid, fd.status.flags.lower_bound_valid);
    CHECK_EQUAL(r.outputs.status.flags.mu_from_longitudinal, fd.status.flags.mu_from_longitudinal);
    CHECK_EQUAL(r.outputs.status.flags.mu_from_lateral, fd.status.flags.mu_from_lateral);
    CHECK_EQUAL(r.outputs.status.flags.mu_held && r.beta_mu.status.flags.mu_identified,
                fd.status.flags.mu_held);
    CHECK(!fd.status.flags.mu_held || r.beta_mu.status.flags.mu_identified);
    CHECK_EQUAL(fd.status.flags.lower_bound_valid,
                r.friction_detail.status.flags.lower_bound_valid);
    CHECK_EQUAL(fd.status.flags.mu_held, r.friction_detail.status.flags.mu_held);
    if (k == 0) CHECK_FALSE(fd.status.flags.lower_bound_valid);
    lower_bound_seen = lower_bound_seen || fd.status.flags.lower_bound_valid;
    // The report's frames are the ones sent, in order (BETAMU_INFO on tick 0 only).
    UNSIGNED_LONGS_EQUAL(k == 0 ? 4u : 3u, r.frame_count);
    for (unsigned i = 0; i < r.frame_count; ++i) {
      const CanFrame& g = h.sink.sent[first + i];
      UNSIGNED_LONGS_EQUAL(r.frames[i].id, g.id);
      for (int b = 0; b < 8; ++b) UNSIGNED_LONGS_EQUAL(r.frames[i].data[b], g.data[b]);
    }
  }
  CHECK_TRUE(lower_bound_seen);
  CHECK_TRUE(h.task.last().friction_detail.status.flags.lower_bound_valid);
}

// Each 0x203 value and bit comes from its own estimator output: set alone, it
// is the only one set in the signals and in the packed frame's byte 6; MuHeld
// needs the published MuIdentified.
TEST(control_task, friction_detail_signals_map_each_output_to_its_own_signal) {
  betamu::core::EstimatorOutputs o;
  o.mu_lower_bound = 0.61f;
  o.mu_uncertainty = 0.07f;
  o.cornering_scale = 1.15f;
  o.status.flags.lower_bound_valid = o.status.flags.mu_from_longitudinal =
      o.status.flags.mu_from_lateral = o.status.flags.mu_held = false;
  protocol::FrictionDetailSignals fd = betamu::task::friction_detail_signals(o, true);
  DOUBLES_EQUAL(0.61f, fd.mu_lower_bound, 0.0);
  DOUBLES_EQUAL(0.07f, fd.mu_uncertainty, 0.0);
  DOUBLES_EQUAL(1.15f, fd.cornering_scale, 0.0);
  for (int b = 0; b < 4; ++b) {
    betamu::core::EstimatorOutputs one = o;
    one.status.flags.lower_bound_valid = (b == 0);
    one.status.flags.mu_from_longitudinal = (b == 1);
    one.status.flags.mu_from_lateral = (b == 2);
    one.status.flags.mu_held = (b == 3);
    fd = betamu::task::friction_detail_signals(one, true);
    CHECK_EQUAL(b == 0, fd.status.flags.lower_bound_valid);
    CHECK_EQUAL(b == 1, fd.status.flags.mu_from_longitudinal);
    CHECK_EQUAL(b == 2, fd.status.flags.mu_from_lateral);
    CHECK_EQUAL(b == 3, fd.status.flags.mu_held);
    CanFrame f;
    protocol::pack_friction_detail(fd, 0, f);
    UNSIGNED_LONGS_EQUAL(1u << (4 + b), f.data[6]);
    // Cleared: nothing set.
    fd = betamu::task::friction_detail_signals(o, true);
    protocol::pack_friction_detail(fd, 0, f);
    UNSIGNED_LONGS_EQUAL(0u, f.data[6]);
  }
  betamu::core::EstimatorOutputs held = o;
  held.status.flags.mu_held = true;
  CHECK_TRUE(betamu::task::friction_detail_signals(held, true).status.flags.mu_held);
  CHECK_FALSE(betamu::task::friction_detail_signals(held, false).status.flags.mu_held);
}

// The estimator's status word has each frame's status bits where the frame
// has them (core/status.hpp): each of the estimator's BETA_MU flags, alone,
// is the same-named flag of the frame's nibble and goes out as byte 6 bit
// 4 + n (test_dbc_agreement holds those to the DBC's start bits).
TEST(control_task, each_estimator_beta_mu_flag_is_its_frame_bit) {
  using betamu::core::EstimatorStatus;
  for (int b = 0; b < 4; ++b) {
    if (b == 2) continue;  // Degraded: the task's (StatusDecision), no estimator flag
    EstimatorStatus st;
    st.flags.beta_valid = (b == 0);
    st.flags.mu_identified = (b == 1);
    st.flags.tire_saturation = (b == 3);
    st.flags.lower_bound_valid = st.flags.mu_held = true;  // FRICTION_DETAIL's: not BETA_MU's
    protocol::BetaMuSignals bm;
    bm.status.value = betamu::core::frame_status_bits(st.value, betamu::core::kBetaMuShift);
    CHECK_EQUAL(b == 0, bm.status.flags.beta_valid);
    CHECK_EQUAL(b == 1, bm.status.flags.mu_identified);
    CHECK_FALSE(bm.status.flags.degraded);
    CHECK_EQUAL(b == 3, bm.status.flags.tire_saturation);
    CanFrame f;
    protocol::pack_beta_mu(bm, 0, f);
    UNSIGNED_LONGS_EQUAL(1u << (4 + b), f.data[6]);
  }
  protocol::BetaMuSignals bm;
  bm.status.flags.degraded = true;
  CanFrame f;
  protocol::pack_beta_mu(bm, 0, f);
  UNSIGNED_LONGS_EQUAL(1u << 6, f.data[6]);
}

// The guard replaces non-finite and out-of-range FRICTION_DETAIL values by
// the "nothing known" values and reports it (FaultCode 6); values in range
// pass untouched.
TEST(control_task, healthy_inputs_clear_every_condition) {
  Harness h(betamu::default_params());
  settle(h);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_FALSE(h.degraded());
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(0, h.task.stats().rejected[idx(RxMsg::Imu)]);
  UNSIGNED_LONGS_EQUAL(29, h.task.stats().accepted[idx(RxMsg::Imu)]);
  UNSIGNED_LONGS_EQUAL(30, h.task.stats().cycles);
  // The sample's age: the frame came 8 ms before the tick.
  UNSIGNED_LONGS_EQUAL(8000, h.task.yaw_rate().age_us);
}

TEST(control_task, frames_of_tick_k_are_those_received_before_it) {
  Harness h(betamu::default_params());
  // The first frames arrive at 2 ms: the tick at 0 has seen nothing, the tick
  // at 10 ms has seen them.
  h.step();
  CHECK_FALSE(h.task.yaw_rate().usable);
  h.step();
  CHECK_TRUE(h.task.yaw_rate().usable);
  UNSIGNED_LONGS_EQUAL(1, h.task.stats().accepted[idx(RxMsg::Imu)]);
}

TEST(control_task, road_wheel_angle_is_steering_wheel_angle_over_ratio) {
  Harness h(betamu::default_params());
  h.feed.steering_wheel_rad = 0.3f;  // 15:1 -> 0.02 rad
  settle(h);
  DOUBLES_EQUAL(0.02, h.task.last().inputs.road_wheel_angle_rad, 1e-6);
  CHECK_TRUE(h.task.last().inputs.steering_valid);
  DOUBLES_EQUAL(20.0 / 0.28, h.task.last().inputs.wheel_speed_radps[3], 0.006);
  DOUBLES_EQUAL(20.0, h.task.last().inputs.motor_current_a[0], 0.011);
}

TEST(control_task, imu_stale_after_30_ms_is_degraded_then_missing_after_100_ms_is_code_1) {
  Harness h(betamu::default_params());
  settle(h);
  h.feed.imu = false;
  // The last IMU frame came at (n-2)*10 ms + 2 ms (seen by the last tick).
  const std::uint64_t last_frame_us = (h.n - 2) * kPeriodUs + kFrameOffsetUs;
  h.run(2);  // ages 18, 28 ms: not stale
  UNSIGNED_LONGS_EQUAL(28000, h.last_tick_us() - last_frame_us);
  CHECK_FALSE(h.degraded());
  h.step();  // 38 ms: stale
  CHECK_TRUE(h.degraded());
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  h.run(6);  // 98 ms: stale, not missing
  UNSIGNED_LONGS_EQUAL(98000, h.last_tick_us() - last_frame_us);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_TRUE(h.task.last().inputs.yaw_rate_valid);
  h.step();  // 108 ms: missing
  UNSIGNED_LONGS_EQUAL(1, h.code());
  CHECK_TRUE(h.degraded());
  CHECK_FALSE(h.beta_valid());
  CHECK_FALSE(h.task.last().decision.beta_inputs_ok);
  CHECK_FALSE(h.task.last().inputs.yaw_rate_valid);
  CHECK_FALSE(h.task.last().inputs.lat_accel_valid);
}

TEST(control_task, steering_missing_is_code_2) {
  Harness h(betamu::default_params());
  settle(h);
  h.feed.steering = false;
  h.run(9);  // 98 ms
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_TRUE(h.degraded());
  h.step();
  UNSIGNED_LONGS_EQUAL(2, h.code());
  CHECK_FALSE(h.beta_valid());
  CHECK_FALSE(h.task.last().inputs.steering_valid);
}

TEST(control_task, wheels_missing_without_ground_speed_is_code_3) {
  Harness h(betamu::default_params());
  settle(h);
  h.feed.wheels_front = h.feed.wheels_rear = false;
  h.run(11);
  UNSIGNED_LONGS_EQUAL(3, h.code());
  CHECK_FALSE(h.task.last().decision.beta_inputs_ok);
  CHECK_FALSE(h.beta_valid());
}

TEST(control_task, one_wheel_frame_missing_is_code_4_and_beta_inputs_stay) {
  Harness h(betamu::default_params());
  settle(h);
  h.feed.wheels_rear = false;
  h.run(11);
  UNSIGNED_LONGS_EQUAL(4, h.code());
  CHECK_TRUE(h.degraded());
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  CHECK_TRUE(h.task.last().inputs.wheel_speed_valid[0]);
  CHECK_FALSE(h.task.last().inputs.wheel_speed_valid[2]);
}

TEST(control_task, motor_currents_missing_is_code_4) {
  Harness h(betamu::default_params());
  settle(h);
  h.feed.motors_front = false;
  h.run(11);
  UNSIGNED_LONGS_EQUAL(4, h.code());
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  CHECK_FALSE(h.task.last().inputs.motor_current_valid[0]);
  CHECK_TRUE(h.task.last().inputs.motor_current_valid[2]);
}

TEST(control_task, valid_bit_0_is_missing_but_the_frame_keeps_the_others_alive) {
  Harness h(betamu::default_params());
  settle(h);
  h.feed.yaw_valid = false;
  h.step();
  UNSIGNED_LONGS_EQUAL(1, h.code());
  CHECK_TRUE(h.degraded());
  CHECK_FALSE(h.task.last().inputs.yaw_rate_valid);
  CHECK_TRUE(h.task.last().inputs.lat_accel_valid);
  CHECK_TRUE(h.task.last().inputs.long_accel_valid);
  CHECK_FALSE(h.task.last().conditions.imu_stale);
  h.feed.yaw_valid = true;
  h.feed.long_valid = false;  // LongAccel missing: Degraded, no code
  h.step();
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_TRUE(h.degraded());
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  h.feed.long_valid = true;
  h.feed.wheel_valid[1] = false;  // one wheel's Valid bit: code 4
  h.step();
  UNSIGNED_LONGS_EQUAL(4, h.code());
}

TEST(control_task, inputs_the_vehicle_does_not_have_are_ignored) {
  Params p = betamu::default_params();
  p.inputs.motor_currents = false;  // and ground_speed false by default
  Harness h(p);
  h.feed.ground = true;        // GROUND_SPEED frames on the bus anyway
  h.feed.motors_front = false; // front inverter silent, rear sends
  settle(h);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_FALSE(h.degraded());
  CHECK_FALSE(h.task.last().inputs.ground_speed_valid);
  CHECK_FALSE(h.task.last().inputs.motor_current_valid[2]);
  UNSIGNED_LONGS_EQUAL(29, h.task.stats().ignored[idx(RxMsg::GroundSpeed)]);
  UNSIGNED_LONGS_EQUAL(29, h.task.stats().ignored[idx(RxMsg::MotorCurrentRear)]);
  UNSIGNED_LONGS_EQUAL(0, h.task.stats().accepted[idx(RxMsg::GroundSpeed)]);
  // A corrupt frame of an input the vehicle does not have is no rejection.
  TimedCanFrame bad;
  protocol::pack_ground_speed(protocol::GroundSpeedSignals{10.0f, true}, 3, bad.frame);
  bad.frame.data[7] ^= 0x55u;
  bad.time_us = h.next_tick_us() - 1000;
  h.src.push(bad);
  h.step();
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_FALSE(h.degraded());
}

TEST(control_task, expected_ground_speed_missing_with_wheels_is_code_8) {
  Params p = betamu::default_params();
  p.inputs.ground_speed = true;
  Harness h(p);
  h.feed.ground = true;
  settle(h);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_TRUE(h.task.last().inputs.ground_speed_valid);
  DOUBLES_EQUAL(20.0, h.task.last().inputs.ground_speed_mps, 0.006);
  h.feed.ground = false;
  h.run(11);
  UNSIGNED_LONGS_EQUAL(8, h.code());
  CHECK_TRUE(h.degraded());
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  // Ground speed back, wheels gone: GROUND_SPEED is the speed source (code 4).
  h.feed.ground = true;
  h.feed.wheels_front = h.feed.wheels_rear = false;
  h.run(11);
  UNSIGNED_LONGS_EQUAL(4, h.code());
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  // Both gone: no speed source.
  h.feed.ground = false;
  h.run(11);
  UNSIGNED_LONGS_EQUAL(3, h.code());
  CHECK_FALSE(h.task.last().decision.beta_inputs_ok);
}

TEST(control_task, rejected_frame_sets_code_5_for_100_ms) {
  Harness h(betamu::default_params());
  settle(h);
  TimedCanFrame bad;
  protocol::pack_steering(protocol::SteeringSignals{0.1f, 0.0f, true}, 9, bad.frame);
  bad.frame.data[7] ^= 0x01u;  // CRC wrong
  const std::uint64_t t_bad = h.next_tick_us() - 5000;
  bad.time_us = t_bad;
  h.src.push(bad);
  h.step();
  UNSIGNED_LONGS_EQUAL(5, h.code());
  CHECK_TRUE(h.degraded());
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(1, h.task.stats().rejected[idx(RxMsg::Steering)]);
  // Still 5 up to 95 ms after the rejected frame, cleared after 100 ms.
  while (h.next_tick_us() - t_bad < 100000) {
    h.step();
    UNSIGNED_LONGS_EQUAL(5, h.code());
  }
  h.run(2);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_FALSE(h.degraded());
}

TEST(control_task, bad_dlc_and_repeated_counter_are_rejected) {
  Harness h(betamu::default_params());
  settle(h);
  // A stuck sender: the IMU repeats its last counter; those frames are
  // rejected, the IMU goes missing and code 1 outranks code 5.
  TimedCanFrame f;
  protocol::ImuSignals s;
  s.yaw_rate_valid = s.lat_accel_valid = s.long_accel_valid = true;
  h.feed.imu = false;
  const std::uint8_t stuck = h.feed.counter[idx(RxMsg::Imu)];
  for (int i = 0; i < 15; ++i) {
    protocol::pack_imu(s, stuck, f.frame);
    f.time_us = h.next_tick_us() - 3000;
    h.src.push(f);
    h.step();
  }
  UNSIGNED_LONGS_EQUAL(15, h.task.stats().rejected[idx(RxMsg::Imu)]);
  UNSIGNED_LONGS_EQUAL(1, h.code());
  CHECK_TRUE(h.task.last().conditions.frame_rejected);
  // A wrong DLC is rejected as well.
  h.feed.imu = true;
  h.run(12);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  protocol::pack_imu(s, 0, f.frame);
  f.frame.len = 7;
  f.time_us = h.next_tick_us() - 500;
  h.src.push(f);
  h.step();
  UNSIGNED_LONGS_EQUAL(5, h.code());
  UNSIGNED_LONGS_EQUAL(16, h.task.stats().rejected[idx(RxMsg::Imu)]);
}

TEST(control_task, counter_resynchronises_after_a_gap) {
  Harness h(betamu::default_params());
  settle(h);
  h.feed.imu = false;
  h.run(20);  // 200 ms gap
  UNSIGNED_LONGS_EQUAL(1, h.code());
  h.feed.counter[idx(RxMsg::Imu)] = static_cast<std::uint8_t>((h.feed.counter[idx(RxMsg::Imu)] + 7u) & 15u);
  h.feed.imu = true;
  h.run(2);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_FALSE(h.task.last().conditions.frame_rejected);
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(0, h.task.stats().rejected[idx(RxMsg::Imu)]);
}

TEST(control_task, published_counters_never_repeat_and_crcs_are_right) {
  Harness h(betamu::default_params());
  h.run(250);
  // 0x200, 0x201, 0x203 every tick; 0x202 after them on ticks 0, 100 and 200
  // (once a second of tick time at 10 ms).
  UNSIGNED_LONGS_EQUAL(250 * 3 + 3, h.sink.sent.size());
  const std::uint32_t order[3] = {protocol::kIdBetaMu, protocol::kIdObserverState,
                                  protocol::kIdFrictionDetail};
  std::size_t i = 0;
  unsigned info_sent = 0;
  for (unsigned k = 0; k < 250; ++k) {
    for (unsigned j = 0; j < 3; ++j, ++i) {
      const CanFrame& f = h.sink.sent[i];
      UNSIGNED_LONGS_EQUAL(order[j], f.id);
      UNSIGNED_LONGS_EQUAL(8, f.len);
      CHECK_FALSE(f.extended);
      UNSIGNED_LONGS_EQUAL(ref_crc(f), f.data[7]);
      // Tick k carries counter k mod 16 on each of its every-tick frames.
      UNSIGNED_LONGS_EQUAL(k % 16, protocol::frame_counter(f));
    }
    if (k % 100 == 0) {
      const CanFrame& f = h.sink.sent[i++];
      UNSIGNED_LONGS_EQUAL(protocol::kIdBetamuInfo, f.id);
      UNSIGNED_LONGS_EQUAL(8, f.len);
      UNSIGNED_LONGS_EQUAL(ref_crc(f), f.data[7]);
      UNSIGNED_LONGS_EQUAL(info_sent % 16, protocol::frame_counter(f));  // +1 per transmission
      ++info_sent;
    }
  }
  UNSIGNED_LONGS_EQUAL(h.sink.sent.size(), i);
  UNSIGNED_LONGS_EQUAL(250 * 3 + 3, h.task.stats().tx_frames);
  UNSIGNED_LONGS_EQUAL(3, h.task.stats().info_frames);
}

// BETAMU_INFO: the software version of the build and the low 24 bits of the
// configuration hash, whose value for the default vehicle is
// 0x20ad6af2f8d4caee (computed independently, docs/configuration.md).
TEST(control_task, info_frame_carries_the_version_and_the_configuration_hash) {
  Harness h(betamu::default_params());
  CHECK(h.task.config_hash() == 0x20ad6af2f8d4caeeull);
  h.step();
  const auto& r = h.task.last();
  CHECK_TRUE(r.info_sent);
  UNSIGNED_LONGS_EQUAL(4, r.frame_count);
  const CanFrame& f = h.sink.sent[3];
  // Bytes 0..2 version, 3..5 hash (little-endian), 6 counter 0, 7 CRC.
  UNSIGNED_LONGS_EQUAL(betamu::task::kSwVersionMajor, f.data[0]);
  UNSIGNED_LONGS_EQUAL(betamu::task::kSwVersionMinor, f.data[1]);
  UNSIGNED_LONGS_EQUAL(betamu::task::kSwVersionPatch, f.data[2]);
  UNSIGNED_LONGS_EQUAL(0xEE, f.data[3]);
  UNSIGNED_LONGS_EQUAL(0xCA, f.data[4]);
  UNSIGNED_LONGS_EQUAL(0xD4, f.data[5]);
  UNSIGNED_LONGS_EQUAL(0x00, f.data[6]);
  UNSIGNED_LONGS_EQUAL(ref_crc(f), f.data[7]);
  protocol::BetamuInfoSignals info;
  CHECK_TRUE(protocol::unpack_betamu_info(f, info));
  UNSIGNED_LONGS_EQUAL(0xd4caeeu, info.config_hash24);
  UNSIGNED_LONGS_EQUAL(0xd4caeeu, r.info.config_hash24);
  // Another configuration, another hash.
  betamu::Params q = betamu::default_params();
  q.observer.pole2_per_s = -13.0f;
  Harness h2(q);
  CHECK(h2.task.config_hash() == betamu::config_hash(q));
  CHECK(h2.task.config_hash() != h.task.config_hash());
  UNSIGNED_LONGS_EQUAL(static_cast<std::uint32_t>(betamu::config_hash(q)) & 0xFFFFFFu,
                       h2.task.info().config_hash24);
}

namespace {
/// The tick times (us) at which the task published BETAMU_INFO over the given
/// tick times (no input frames: the schedule does not depend on them).
std::vector<std::uint64_t> info_ticks(const betamu::Params& p, const std::vector<std::uint64_t>& times,
                                      std::vector<std::uint8_t>* counters = nullptr) {
  betamu::task::ControlTask task;
  task.init(p);
  Source src;
  Sink sink;
  std::vector<std::uint64_t> out;
  for (std::uint64_t t : times) {
    src.limit_us = t;
    sink.sent.clear();
    task.tick(t, src, sink, nullptr);
    UNSIGNED_LONGS_EQUAL(task.last().frame_count, sink.sent.size());
    if (task.last().info_sent) {
      UNSIGNED_LONGS_EQUAL(protocol::kIdBetamuInfo, sink.sent.back().id);
      out.push_back(t);
      if (counters != nullptr) counters->push_back(protocol::frame_counter(sink.sent.back()));
    } else {
      for (const CanFrame& f : sink.sent) CHECK(f.id != protocol::kIdBetamuInfo);
    }
  }
  return out;
}
std::vector<std::uint64_t> grid(std::uint64_t t0, std::uint64_t period, std::uint64_t n) {
  std::vector<std::uint64_t> v;
  for (std::uint64_t k = 0; k < n; ++k) v.push_back(t0 + k * period);
  return v;
}
}  // namespace

// Once a second of tick time on the grid of the first tick, whatever the
// period and the time base; identical on every run (replay is deterministic).
TEST(control_task, info_frame_goes_out_at_tick_0_and_once_a_second_of_tick_time) {
  const betamu::Params p = betamu::default_params();
  // 10 ms from an arbitrary start: ticks 0, 100, 200, ... (1 s apart exactly).
  const std::uint64_t t0 = 1700000000123456ull;
  std::vector<std::uint8_t> counters;
  const auto a = info_ticks(p, grid(t0, 10000, 1001), &counters);
  UNSIGNED_LONGS_EQUAL(11, a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CHECK(a[i] == t0 + i * 1000000ull);
    UNSIGNED_LONGS_EQUAL(i % 16, counters[i]);
  }
  CHECK(a == info_ticks(p, grid(t0, 10000, 1001)));  // the same ticks again
  // 3 ms (does not divide 1 s): the first tick at or after each whole second
  // of the first tick's grid, never drifting: 0, 1.002, 2.001, 3.000 s.
  const auto b = info_ticks(p, grid(0, 3000, 1001));
  UNSIGNED_LONGS_EQUAL(4, b.size());
  CHECK(b[0] == 0u);
  CHECK(b[1] == 1002000u);
  CHECK(b[2] == 2001000u);
  CHECK(b[3] == 3000000u);
  // Skipped ticks (missed deadlines) do not shift the grid: with ticks 100
  // and 101 missing, the next tick (102) sends, then 200 again.
  std::vector<std::uint64_t> skipped = grid(0, 10000, 301);
  skipped.erase(skipped.begin() + 100, skipped.begin() + 102);
  const auto c = info_ticks(p, skipped);
  UNSIGNED_LONGS_EQUAL(4, c.size());
  CHECK(c[1] == 1020000u);
  CHECK(c[2] == 2000000u);
  CHECK(c[3] == 3000000u);
  // A gap longer than the info period (a replay restart after a gap of the
  // log): due at the first tick after it, and the grid starts there.
  std::vector<std::uint64_t> gap = grid(0, 10000, 150);
  for (std::uint64_t t : grid(5555000, 10000, 200)) gap.push_back(t);
  const auto d = info_ticks(p, gap);
  UNSIGNED_LONGS_EQUAL(4, d.size());
  CHECK(d[0] == 0u);
  CHECK(d[1] == 1000000u);
  CHECK(d[2] == 5555000u);
  CHECK(d[3] == 6555000u);
  // Tick time going backwards restarts the schedule: due at the jump's tick.
  std::vector<std::uint64_t> back = grid(2000000000ull, 10000, 50);
  for (std::uint64_t t : grid(1000000ull, 10000, 101)) back.push_back(t);
  const auto e = info_ticks(p, back);
  UNSIGNED_LONGS_EQUAL(3, e.size());
  CHECK(e[0] == 2000000000ull);
  CHECK(e[1] == 1000000u);
  CHECK(e[2] == 2000000u);
}

// A refused BETAMU_INFO is a transmit failure like any other frame's (code 9).
TEST(control_task, a_refused_info_frame_is_a_transmit_failure) {
  Harness h(betamu::default_params());
  settle(h);  // ticks 0..29
  h.run(70);  // ..99
  UNSIGNED_LONGS_EQUAL(0, h.code());
  struct RefuseInfo : betamu::task::FrameSink {
    std::vector<CanFrame> sent;
    bool send(const CanFrame& f) override {
      if (f.id == protocol::kIdBetamuInfo) return false;
      sent.push_back(f);
      return true;
    }
  } refuse;
  const std::uint32_t failures = h.task.stats().tx_failures;
  h.feed.emit((h.n - 1) * kPeriodUs + kFrameOffsetUs, h.src);
  h.src.limit_us = h.n * kPeriodUs;
  h.task.tick(h.n * kPeriodUs, h.src, refuse, &h.clock);  // tick 100: BETAMU_INFO due
  ++h.n;
  CHECK_TRUE(h.task.last().info_sent);
  UNSIGNED_LONGS_EQUAL(failures + 1, h.task.stats().tx_failures);
  h.step();
  UNSIGNED_LONGS_EQUAL(9, h.code());
}

TEST(control_task, overrun_is_counted_and_sets_code_7_for_100_ms) {
  Harness h(betamu::default_params());
  settle(h);
  CHECK(h.task.stats().exec_time_max_us <= 10000);
  h.clock.step_us = 10001;  // this tick takes longer than the period
  h.step();
  UNSIGNED_LONGS_EQUAL(1, h.task.stats().overruns);
  UNSIGNED_LONGS_EQUAL(10001, h.task.stats().exec_time_last_us);
  UNSIGNED_LONGS_EQUAL(10001, h.task.stats().exec_time_max_us);
  UNSIGNED_LONGS_EQUAL(0, h.code());  // the frames of that tick were built before it ended
  h.clock.step_us = 100;
  h.step();
  UNSIGNED_LONGS_EQUAL(7, h.code());
  CHECK_FALSE(h.degraded());
  h.run(8);
  UNSIGNED_LONGS_EQUAL(7, h.code());
  h.step();
  UNSIGNED_LONGS_EQUAL(0, h.code());
  UNSIGNED_LONGS_EQUAL(1, h.task.stats().overruns);
  // The scheduler's missed deadlines count as overruns too.
  h.task.note_missed_deadlines(3, h.next_tick_us());
  h.step();
  UNSIGNED_LONGS_EQUAL(4, h.task.stats().overruns);
  UNSIGNED_LONGS_EQUAL(7, h.code());
}

TEST(control_task, transmit_failure_and_bus_off_are_code_9) {
  Harness h(betamu::default_params());
  settle(h);
  h.sink.fail = true;
  h.step();
  UNSIGNED_LONGS_EQUAL(3, h.task.stats().tx_failures);  // all three frames of the tick
  h.sink.fail = false;
  h.step();
  UNSIGNED_LONGS_EQUAL(9, h.code());
  h.run(10);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  h.sink.off = true;
  h.sink.events = 1;
  h.step();
  UNSIGNED_LONGS_EQUAL(9, h.code());
  CHECK_FALSE(h.degraded());
  h.sink.off = false;
  h.run(9);  // held 100 ms after the last tick that saw it
  UNSIGNED_LONGS_EQUAL(9, h.code());
  h.step();
  UNSIGNED_LONGS_EQUAL(0, h.code());
}

namespace {
/// FaultCode of the newest OBSERVER_STATE frame sent (0x203 follows it in a tick).
unsigned published_code(const Harness& h) {
  for (auto it = h.sink.sent.rbegin(); it != h.sink.sent.rend(); ++it) {
    if (it->id != protocol::kIdObserverState) continue;
    protocol::ObserverStateSignals os;
    CHECK_TRUE(protocol::unpack_observer_state(*it, os));
    return os.fault_code;
  }
  FAIL("no OBSERVER_STATE frame sent");
  return 0;
}
}  // namespace

// A bus-off that the next received data frame ends (SocketCAN, bxCAN's
// automatic recovery) is over before the tick looks: it must still reach the
// bus as FaultCode 9 in OBSERVER_STATE, held 100 ms after the last bus-off
// event, with every input present (BetaValid stays the estimator's).
TEST(control_task, a_bus_off_ended_by_traffic_is_code_9_on_the_bus_for_100_ms) {
  Harness h(betamu::default_params());
  settle(h);
  h.run(70);
  UNSIGNED_LONGS_EQUAL(0, published_code(h));
  h.sink.events = 1;  // bus-off began and ended since the last tick
  h.step();
  const std::uint64_t event_us = h.last_tick_us();
  UNSIGNED_LONGS_EQUAL(9, published_code(h));
  CHECK_TRUE(h.beta_valid());
  CHECK_FALSE(h.degraded());
  unsigned ticks_with_9 = 1;
  while (h.next_tick_us() - event_us < 100000) {
    h.step();
    UNSIGNED_LONGS_EQUAL(9, published_code(h));
    ++ticks_with_9;
  }
  UNSIGNED_LONGS_EQUAL(10, ticks_with_9);  // 100 ms at 10 ms
  h.step();
  UNSIGNED_LONGS_EQUAL(0, published_code(h));
  // A second event restarts the hold; the count wrapping is an event too.
  h.sink.events = 0xFFFFFFFFu;
  h.step();
  UNSIGNED_LONGS_EQUAL(9, published_code(h));
  h.run(10);
  UNSIGNED_LONGS_EQUAL(0, published_code(h));
  h.sink.events = 0u;
  h.step();
  UNSIGNED_LONGS_EQUAL(9, published_code(h));
}

TEST(control_task, unknown_and_extended_identifiers_are_counted_and_dropped) {
  Harness h(betamu::default_params());
  settle(h);
  TimedCanFrame f;
  protocol::ImuSignals s;
  protocol::pack_imu(s, 5, f.frame);
  f.frame.extended = true;  // 29-bit 0x100 is not the IMU
  f.time_us = h.next_tick_us() - 100;
  h.src.push(f);
  f.frame.extended = false;
  f.frame.id = 0x555;
  h.src.push(f);
  h.step();
  UNSIGNED_LONGS_EQUAL(2, h.task.stats().unknown_frames);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_FALSE(h.degraded());
}

TEST(control_task, inputs_that_return_clear_the_faults_within_200_ms_after_a_reinit) {
  Harness h(betamu::default_params());
  settle(h);
  UNSIGNED_LONGS_EQUAL(0, h.task.stats().estimator_resets);
  h.feed.imu = h.feed.steering = false;
  h.run(100);  // 1 s outage
  UNSIGNED_LONGS_EQUAL(1, h.code());
  h.feed.imu = h.feed.steering = true;
  const std::uint64_t back_us = h.next_tick_us();
  while (h.code() != 0 && h.next_tick_us() - back_us < 300000) h.step();
  CHECK(h.last_tick_us() - back_us <= 200000);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK_FALSE(h.degraded());
  CHECK_TRUE(h.task.last().decision.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(1, h.task.stats().estimator_resets);
}

// can-matrix.md: "estimates return to valid within 200 ms after their inputs
// return" -- the published BetaValid, for each input the beta depends on (IMU,
// steering, every speed source), after an outage shorter than the observer's
// re-initialisation threshold (150 ms, missing for about 50 ms) and after a
// long one (1 s, re-initialised); the published beta is finite and back near
// its value before the outage (straight driving: 0) by then.
TEST(control_task, published_beta_is_valid_again_within_200_ms_after_each_input_returns) {
  enum Input { Imu, Steering, Speed };
  for (int input = Imu; input <= Speed; ++input) {
    for (unsigned outage_ticks : {15u, 100u}) {
      Harness h(betamu::default_params());
      settle(h);
      h.run(70);  // 1 s of healthy driving: the estimator's own validity is settled
      CHECK_TRUE(h.beta_valid());
      auto set = [&h, input](bool on) {
        if (input == Imu) h.feed.imu = on;
        if (input == Steering) h.feed.steering = on;
        if (input == Speed) h.feed.wheels_front = h.feed.wheels_rear = on;
      };
      set(false);
      h.run(outage_ticks);
      CHECK_FALSE(h.beta_valid());  // missing for > 100 ms: BetaValid 0
      UNSIGNED_LONGS_EQUAL(input == Imu ? 1u : input == Steering ? 2u : 3u, h.code());
      set(true);
      const std::uint64_t back_us = h.next_tick_us();
      while (!h.beta_valid() && h.next_tick_us() - back_us < 400000) h.step();
      CHECK_TRUE(h.beta_valid());
      CHECK(h.last_tick_us() - back_us <= 200000);
      const float beta = h.task.last().beta_mu.body_slip_angle_rad;
      CHECK_TRUE(std::isfinite(beta));
      DOUBLES_EQUAL(0.0, beta, 0.01);
      UNSIGNED_LONGS_EQUAL(outage_ticks >= 50u ? 1u : 0u, h.task.stats().estimator_resets);
    }
  }
}

TEST(control_task, a_short_outage_does_not_reinitialise) {
  Harness h(betamu::default_params());
  settle(h);
  h.feed.imu = false;
  h.run(20);  // 200 ms: missing for about 100 ms
  UNSIGNED_LONGS_EQUAL(1, h.code());
  h.feed.imu = true;
  h.run(3);
  UNSIGNED_LONGS_EQUAL(0, h.code());
  UNSIGNED_LONGS_EQUAL(0, h.task.stats().estimator_resets);
}

TEST(control_task, frames_from_the_future_count_as_received_at_the_tick) {
  Harness h(betamu::default_params());
  settle(h);
  h.feed.imu = false;
  TimedCanFrame f;
  protocol::ImuSignals s;
  s.yaw_rate_valid = s.lat_accel_valid = s.long_accel_valid = true;
  protocol::pack_imu(s, protocol::next_counter(h.feed.counter[idx(RxMsg::Imu)]), f.frame);
  f.time_us = h.next_tick_us() + 50000;
  h.src.limit_us = ~0ull;
  h.src.push(f);
  h.task.tick(h.next_tick_us(), h.src, h.sink, nullptr);
  UNSIGNED_LONGS_EQUAL(0, h.task.yaw_rate().age_us);
}

TEST(control_task, shadow_linear_estimator_runs_on_the_same_inputs) {
  betamu::core::Estimator linear;
  Harness h(betamu::default_params(), &linear);
  settle(h);
  CHECK_TRUE(h.task.last().has_linear);
  CHECK(std::isfinite(h.task.last().beta_linear_rad));
  Harness h2(betamu::default_params());
  settle(h2);
  CHECK_FALSE(h2.task.last().has_linear);
  // The published frames do not depend on the shadow.
  for (std::size_t i = 0; i < h.sink.sent.size(); ++i) {
    for (int b = 0; b < 8; ++b) UNSIGNED_LONGS_EQUAL(h2.sink.sent[i].data[b], h.sink.sent[i].data[b]);
  }
}

namespace {
/// IMU frames whose yaw rate is a ramp in the send time (slope_radps2 rad/s
/// per s), sent every 10 ms at phase_us after each 10 ms boundary (with
/// late_us added to every third frame), ticks on the boundaries. Returns the
/// estimator's yaw-rate input at each tick from the 5th on, minus the ramp's
/// value one period before that tick.
std::vector<double> ramp_input_errors(std::uint64_t phase_us, std::uint64_t late_us,
                                      double slope_radps2) {
  betamu::task::ControlTask task;
  task.init(betamu::default_params());
  Source src;
  Sink sink;
  std::uint8_t counter = 0;
  std::vector<double> err;
  for (std::uint64_t n = 0; n < 40; ++n) {
    const std::uint64_t tick = 100000 + n * kPeriodUs;
    // The frame of the slot before this tick (sent at its phase, maybe late).
    const std::uint64_t send = tick - kPeriodUs + phase_us + ((n % 3u) == 0u ? late_us : 0u);
    protocol::ImuSignals s;
    s.yaw_rate_radps = static_cast<float>(slope_radps2 * static_cast<double>(send) * 1e-6);
    s.yaw_rate_valid = s.lat_accel_valid = s.long_accel_valid = true;
    TimedCanFrame f;
    f.time_us = send;
    counter = protocol::next_counter(counter);
    protocol::pack_imu(s, counter, f.frame);
    src.push(f);
    src.limit_us = tick;
    task.tick(tick, src, sink, nullptr);
    if (n >= 5) {
      const double want = slope_radps2 * static_cast<double>(tick - kPeriodUs) * 1e-6;
      err.push_back(double(task.last().inputs.yaw_rate_radps) - want);
    }
  }
  return err;
}
}  // namespace

// Tick phase (docs/observer.md): the estimator's inputs must not depend on where the 10 ms sender
// phases fall relative to the ticks. Every signal is taken at tick - 10 ms,
// interpolated between its last two samples: a ramp reads the same whatever
// the phase, to within the signal's resolution (0.0001 rad/s).
TEST(control_task, inputs_are_interpolated_one_period_before_the_tick_whatever_the_phase) {
  for (std::uint64_t phase : {300u, 2000u, 5000u, 9700u}) {
    for (double e : ramp_input_errors(phase, 0, 0.5)) DOUBLES_EQUAL(0.0, e, 1.5e-4);
  }
}

// A frame that misses its tick (sent 0.3 ms before the boundary, 0.5 ms late)
// leaves the input held at that frame's value: off by the lateness's share of
// one period's change (0.5 rad/s^2 * 0.2 ms = 1e-4 rad/s), not by a whole
// period's change (5e-3 rad/s) as a last-sample-hold would be.
TEST(control_task, a_frame_that_misses_its_tick_moves_the_input_by_its_lateness_only) {
  const std::vector<double> err = ramp_input_errors(9700, 500, 0.5);
  double worst = 0.0;
  for (double e : err) worst = std::fmax(worst, std::fabs(e));
  CHECK(worst <= 0.25e-3);
  CHECK(worst >= 0.5e-4);  // the late frames are seen (the case is exercised)
}

// After a gap of more than 30 ms the newest sample is used as it is (no
// interpolation towards a sample from before the outage).
TEST(control_task, after_a_gap_the_newest_sample_is_used_as_it_is) {
  Harness h(betamu::default_params());
  h.feed.yaw_rate_radps = 0.1f;
  settle(h);
  h.feed.imu = false;
  h.run(5);
  h.feed.imu = true;
  h.feed.yaw_rate_radps = 0.3f;
  h.step();  // the tick that first sees the new frame, 60 ms after the last one
  DOUBLES_EQUAL(0.3, h.task.last().inputs.yaw_rate_radps, 1e-4);
  h.feed.yaw_rate_radps = 0.5f;
  h.step();  // 10 ms later: the value at tick - 10 ms, 8 ms after the 0.3 frame
  DOUBLES_EQUAL(0.3 + 0.8 * 0.2, h.task.last().inputs.yaw_rate_radps, 1e-4);
}

// The tick time going backwards (a time base that was reset or jumped):
// frames received "after" the tick must not look fresh forever. The task
// restarts its receive state as after an outage: 100,000 silent ticks after a
// jump back of 2000 s give BetaValid 0 and the missing-input FaultCodes within
// 100 ms; with fresh frames after the jump the estimates return within 200 ms.
TEST(control_task, silence_after_the_tick_time_goes_backwards_is_missing_within_100_ms) {
  Harness h(betamu::default_params());
  h.n = 200000;  // 2000 s
  settle(h);
  h.run(70);
  CHECK_TRUE(h.beta_valid());
  UNSIGNED_LONGS_EQUAL(0, h.code());
  h.feed.imu = h.feed.steering = h.feed.wheels_front = h.feed.wheels_rear = false;
  h.feed.motors_front = h.feed.motors_rear = false;
  h.n = 100;  // back to 1 s
  const std::uint64_t jump_us = h.next_tick_us();
  unsigned bad_ticks = 0;
  for (unsigned i = 0; i < 100000; ++i) {
    h.step();
    const bool late = h.last_tick_us() - jump_us >= 100000;
    const auto& d = h.task.last().decision;
    if (late && (h.beta_valid() || h.code() != 1 || (d.active_codes & 0x1Eu) != 0x1Eu)) {
      ++bad_ticks;
    }
  }
  UNSIGNED_LONGS_EQUAL(0, bad_ticks);
  CHECK_FALSE(h.beta_valid());
  UNSIGNED_LONGS_EQUAL(1, h.code());
}

TEST(control_task, fresh_frames_after_the_tick_time_goes_backwards_give_estimates_within_200_ms) {
  Harness h(betamu::default_params());
  h.n = 200000;
  settle(h);
  h.run(70);
  CHECK_TRUE(h.beta_valid());
  const auto resets = h.task.stats().estimator_resets;
  h.n = 100;  // back to 1 s; the senders go on in the new time base
  const std::uint64_t jump_us = h.next_tick_us();
  h.step();
  while (!(h.beta_valid() && h.code() == 0) && h.next_tick_us() - jump_us < 400000) h.step();
  CHECK_TRUE(h.beta_valid());
  UNSIGNED_LONGS_EQUAL(0, h.code());
  CHECK(h.last_tick_us() - jump_us <= 200000);
  DOUBLES_EQUAL(0.0, h.task.last().beta_mu.body_slip_angle_rad, 0.01);
  UNSIGNED_LONGS_EQUAL(resets + 1u, h.task.stats().estimator_resets);
  // And it stays so.
  h.run(100);
  CHECK_TRUE(h.beta_valid());
  UNSIGNED_LONGS_EQUAL(0, h.code());
}

// The task's expected inputs are the frame table's rows under the vehicle's
// inputs.* flags: IMU and steering always, each optional frame exactly when
// its flag is set, for all eight flag combinations.
TEST(control_task, expected_inputs_follow_the_frame_table_flags) {
  for (unsigned mask = 0; mask < 8u; ++mask) {
    Params p = betamu::default_params();
    p.inputs.ground_speed = (mask & 1u) != 0u;
    p.inputs.wheel_speeds = (mask & 2u) != 0u;
    p.inputs.motor_currents = (mask & 4u) != 0u;
    betamu::task::ControlTask task;
    task.init(p);
    CHECK_TRUE(task.expected(RxMsg::Imu));
    CHECK_TRUE(task.expected(RxMsg::Steering));
    CHECK_EQUAL(p.inputs.wheel_speeds, task.expected(RxMsg::WheelSpeedFront));
    CHECK_EQUAL(p.inputs.wheel_speeds, task.expected(RxMsg::WheelSpeedRear));
    CHECK_EQUAL(p.inputs.motor_currents, task.expected(RxMsg::MotorCurrentFront));
    CHECK_EQUAL(p.inputs.motor_currents, task.expected(RxMsg::MotorCurrentRear));
    CHECK_EQUAL(p.inputs.ground_speed, task.expected(RxMsg::GroundSpeed));
    CHECK_FALSE(task.expected(RxMsg::Count));
    for (std::uint32_t i = 0; i < betamu::protocol::kRxMsgCount; ++i) {
      CHECK_EQUAL(betamu::protocol::rx_expected(betamu::protocol::kRxFrames[i], p.inputs),
                  task.expected(static_cast<RxMsg>(i)));
    }
  }
}
