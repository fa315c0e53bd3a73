// Tests of the control task's status table (firmware/task/status.hpp) against
// the rows of docs/can-matrix.md, one condition at a time and in
// combination (the smallest active FaultCode wins).
#include "betamu/task/status.hpp"

#include <CppUTest/TestHarness.h>

using betamu::task::beta_inputs_present;
using betamu::task::decide_status;
using betamu::task::kImplYawRate;
using betamu::task::no_speed_source;
using betamu::task::FaultCode;
using betamu::task::StatusConditions;
using betamu::task::StatusDecision;

namespace {
/// Everything present and healthy on the default vehicle (wheels, no GROUND_SPEED).
StatusConditions healthy() {
  StatusConditions c;
  c.any_wheel_speed = true;
  return c;
}
unsigned code(const StatusDecision& d) { return static_cast<unsigned>(d.fault_code); }
}  // namespace

TEST_GROUP(status){};

TEST(status, healthy_inputs_are_no_fault) {
  const StatusDecision d = decide_status(healthy());
  CHECK_FALSE(d.degraded);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(0, code(d));
  UNSIGNED_LONGS_EQUAL(0, d.active_codes);
}

TEST(status, imu_stale_is_degraded_without_code) {
  StatusConditions c = healthy();
  c.imu_stale = true;
  const StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(0, code(d));
}

TEST(status, imu_missing_is_code_1_and_no_beta) {
  StatusConditions c = healthy();
  c.imu_stale = true;
  c.imu_missing = true;
  const StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  CHECK_FALSE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(1, code(d));
}

TEST(status, long_accel_missing_is_degraded_without_code) {
  StatusConditions c = healthy();
  c.long_accel_missing = true;
  const StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(0, code(d));
}

TEST(status, steering_stale_is_degraded_missing_is_code_2) {
  StatusConditions c = healthy();
  c.steering_stale = true;
  StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(0, code(d));
  c.steering_missing = true;
  d = decide_status(c);
  CHECK_FALSE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(2, code(d));
}

TEST(status, no_speed_source_without_ground_speed_is_code_3) {
  StatusConditions c = healthy();
  c.any_wheel_speed = false;
  c.wheel_speed_missing = true;
  const StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  CHECK_TRUE(d.no_speed_source);
  CHECK_FALSE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(3, code(d));
  // Code 4 is active as well, but 3 is smaller.
  CHECK((d.active_codes & (1u << 4)) != 0u);
}

TEST(status, ground_speed_alone_is_a_speed_source) {
  StatusConditions c = healthy();
  c.ground_speed_expected = true;
  c.any_wheel_speed = false;
  c.wheel_speed_missing = true;
  const StatusDecision d = decide_status(c);
  CHECK_FALSE(d.no_speed_source);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(4, code(d));
}

TEST(status, ground_speed_and_wheels_missing_is_code_3) {
  StatusConditions c = healthy();
  c.ground_speed_expected = true;
  c.ground_speed_missing = true;
  c.any_wheel_speed = false;
  c.wheel_speed_missing = true;
  const StatusDecision d = decide_status(c);
  CHECK_TRUE(d.no_speed_source);
  UNSIGNED_LONGS_EQUAL(3, code(d));
  CHECK((d.active_codes & (1u << 8)) == 0u);  // 8 needs the wheels present
}

TEST(status, expected_ground_speed_missing_with_wheels_is_code_8) {
  StatusConditions c = healthy();
  c.ground_speed_expected = true;
  c.ground_speed_stale = true;
  c.ground_speed_missing = true;
  const StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(8, code(d));
}

TEST(status, wheel_or_motor_missing_is_code_4_beta_unchanged) {
  StatusConditions c = healthy();
  c.motor_current_missing = true;
  StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(4, code(d));
  c = healthy();
  c.wheel_speed_missing = true;  // one wheel gone, others present
  d = decide_status(c);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(4, code(d));
}

TEST(status, stale_wheel_or_motor_frame_is_degraded_without_code) {
  StatusConditions c = healthy();
  c.wheel_speed_stale = true;
  StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  UNSIGNED_LONGS_EQUAL(0, code(d));
  c = healthy();
  c.motor_current_stale = true;
  d = decide_status(c);
  CHECK_TRUE(d.degraded);
  UNSIGNED_LONGS_EQUAL(0, code(d));
}

TEST(status, rejected_frame_is_code_5_and_degraded) {
  StatusConditions c = healthy();
  c.frame_rejected = true;
  const StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(5, code(d));
}

TEST(status, numeric_guard_overrun_can_fault_are_codes_6_7_9_not_degraded) {
  StatusConditions c = healthy();
  c.numeric_guard = true;
  StatusDecision d = decide_status(c);
  CHECK_FALSE(d.degraded);
  UNSIGNED_LONGS_EQUAL(6, code(d));
  c = healthy();
  c.overrun = true;
  d = decide_status(c);
  CHECK_FALSE(d.degraded);
  UNSIGNED_LONGS_EQUAL(7, code(d));
  c = healthy();
  c.can_fault = true;
  d = decide_status(c);
  CHECK_FALSE(d.degraded);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(9, code(d));
}

TEST(status, smallest_active_code_wins) {
  StatusConditions c = healthy();
  c.can_fault = true;
  c.overrun = true;
  c.numeric_guard = true;
  c.frame_rejected = true;
  c.motor_current_missing = true;
  UNSIGNED_LONGS_EQUAL(4, code(decide_status(c)));
  c.steering_missing = true;
  UNSIGNED_LONGS_EQUAL(2, code(decide_status(c)));
  c.imu_missing = true;
  const StatusDecision d = decide_status(c);
  UNSIGNED_LONGS_EQUAL(1, code(d));
  UNSIGNED_LONGS_EQUAL((1u << 1) | (1u << 2) | (1u << 4) | (1u << 5) | (1u << 6) | (1u << 7) |
                           (1u << 9),
                       d.active_codes);
}

TEST(status, nothing_received_yet_names_the_imu) {
  // The first tick: every input missing.
  StatusConditions c;
  c.imu_stale = c.imu_missing = c.long_accel_missing = true;
  c.steering_stale = c.steering_missing = true;
  c.wheel_speed_stale = c.wheel_speed_missing = true;
  c.motor_current_stale = c.motor_current_missing = true;
  const StatusDecision d = decide_status(c);
  CHECK_TRUE(d.degraded);
  CHECK_FALSE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(1, code(d));
}

// Inputs excluded as implausible (docs/plausibility.md): their own codes
// 10..15 instead of 1..4, Degraded, and missing for BetaValid.
TEST(status, implausible_inputs_raise_10_to_15_and_count_as_missing) {
  using namespace betamu::task;
  struct Row {
    std::uint16_t bits;
    unsigned code;
    bool beta_ok;
  };
  const Row rows[] = {
      {kImplYawRate, 10, false},  {kImplLatAccel, 11, false}, {kImplLongAccel, 12, true},
      {kImplSteering, 13, false}, {1u << 5, 14, true},        {kImplGroundSpeed, 15, true},
  };
  for (const Row& r : rows) {
    StatusConditions c = healthy();
    c.implausible = r.bits;
    const StatusDecision d = decide_status(c);
    UNSIGNED_LONGS_EQUAL(r.code, code(d));
    UNSIGNED_LONGS_EQUAL(1u << r.code, d.active_codes);
    CHECK_TRUE(d.degraded);
    CHECK_EQUAL(r.beta_ok, d.beta_inputs_ok);
  }
  // Every wheel excluded, no GROUND_SPEED: no speed source for BetaValid,
  // but FaultCode 14, not 3.
  StatusConditions c = healthy();
  c.implausible = kImplWheels;
  c.any_wheel_plausible = false;
  StatusDecision d = decide_status(c);
  CHECK_FALSE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(14, code(d));
  // GROUND_SPEED excluded, wheels present: the wheels carry BetaValid.
  c = healthy();
  c.ground_speed_expected = true;
  c.implausible = kImplGroundSpeed;
  d = decide_status(c);
  CHECK_TRUE(d.beta_inputs_ok);
  UNSIGNED_LONGS_EQUAL(15, code(d));
  // The smallest code wins: a rejected frame (5) outranks an excluded yaw rate.
  c = healthy();
  c.frame_rejected = true;
  c.implausible = static_cast<std::uint16_t>(kImplYawRate | kImplGroundSpeed);
  d = decide_status(c);
  UNSIGNED_LONGS_EQUAL(5, code(d));
  UNSIGNED_LONGS_EQUAL((1u << 5) | (1u << 10) | (1u << 15), d.active_codes);
}

// The re-initialisation rule's beta_inputs_present is decide_status's
// beta_inputs_ok without the plausibility exclusions, so the control task
// decides the status once per tick, after the estimator.
TEST(status, beta_inputs_present_ignores_the_exclusions_only) {
  StatusConditions c = healthy();
  CHECK_TRUE(beta_inputs_present(c));
  CHECK_TRUE(decide_status(c).beta_inputs_ok);
  c.implausible = kImplYawRate;
  CHECK_TRUE(beta_inputs_present(c));
  CHECK_FALSE(decide_status(c).beta_inputs_ok);
  c = healthy();
  c.imu_missing = true;
  CHECK_FALSE(beta_inputs_present(c));
  c = healthy();
  c.steering_missing = true;
  CHECK_FALSE(beta_inputs_present(c));
  c = healthy();
  c.any_wheel_speed = false;
  c.ground_speed_expected = false;
  CHECK_TRUE(no_speed_source(c));
  CHECK_FALSE(beta_inputs_present(c));
}
