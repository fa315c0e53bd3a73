#include "betamu/task/status.hpp"

namespace betamu::task {

namespace {
std::uint16_t bit(FaultCode code) {
  return static_cast<std::uint16_t>(1u << static_cast<unsigned>(code));
}
}  // namespace

bool no_speed_source(const StatusConditions& c) {
  const bool ground_usable = c.ground_speed_expected && !c.ground_speed_missing;
  return !ground_usable && !c.any_wheel_speed;
}

bool beta_inputs_present(const StatusConditions& c) {
  return !c.imu_missing && !c.steering_missing && !no_speed_source(c);
}

StatusDecision decide_status(const StatusConditions& c) {
  StatusDecision d{};
  const bool ground_usable = c.ground_speed_expected && !c.ground_speed_missing;
  d.no_speed_source = no_speed_source(c);

  std::uint16_t codes = 0;
  if (c.imu_missing) codes |= bit(FaultCode::ImuMissing);
  if (c.steering_missing) codes |= bit(FaultCode::SteeringMissing);
  if (d.no_speed_source) codes |= bit(FaultCode::NoSpeedSource);
  if (c.wheel_speed_missing || c.motor_current_missing) codes |= bit(FaultCode::WheelOrMotorMissing);
  if (c.frame_rejected) codes |= bit(FaultCode::FrameRejected);
  if (c.numeric_guard) codes |= bit(FaultCode::NumericGuard);
  if (c.overrun) codes |= bit(FaultCode::Overrun);
  if (c.ground_speed_expected && c.ground_speed_missing && c.any_wheel_speed) {
    codes |= bit(FaultCode::GroundSpeedMissing);
  }
  if (c.can_fault) codes |= bit(FaultCode::CanFault);
  const std::uint16_t x = c.implausible;
  if ((x & kImplYawRate) != 0u) codes |= bit(FaultCode::YawRateImplausible);
  if ((x & kImplLatAccel) != 0u) codes |= bit(FaultCode::LatAccelImplausible);
  if ((x & kImplLongAccel) != 0u) codes |= bit(FaultCode::LongAccelImplausible);
  if ((x & kImplSteering) != 0u) codes |= bit(FaultCode::SteeringImplausible);
  if ((x & kImplWheels) != 0u) codes |= bit(FaultCode::WheelSpeedImplausible);
  if ((x & kImplGroundSpeed) != 0u) codes |= bit(FaultCode::GroundSpeedImplausible);
  d.active_codes = codes;

  d.fault_code = FaultCode::None;
  for (unsigned n = 1; n <= 15u; ++n) {
    if ((codes & (1u << n)) != 0u) {
      d.fault_code = static_cast<FaultCode>(n);
      break;
    }
  }

  // Degraded: some expected input stale or missing, or a frame rejected in the
  // last 100 ms (missing implies stale; a Valid bit of 0 counts as missing).
  d.degraded = c.imu_stale || c.imu_missing || c.long_accel_missing || c.steering_stale ||
               c.steering_missing || c.wheel_speed_stale || c.wheel_speed_missing ||
               c.motor_current_stale || c.motor_current_missing || c.ground_speed_stale ||
               c.ground_speed_missing || d.no_speed_source || c.frame_rejected || x != 0u;

  // An excluded input counts as missing for BetaValid (its code is 10..15,
  // not 1..3).
  const bool ground_plausible = ground_usable && (x & kImplGroundSpeed) == 0u;
  const bool wheels_plausible = c.any_wheel_speed && c.any_wheel_plausible;
  const bool speed_ok = ground_plausible || wheels_plausible;
  d.beta_inputs_ok = !c.imu_missing && !c.steering_missing && !d.no_speed_source &&
                     (x & (kImplYawRate | kImplLatAccel | kImplSteering)) == 0u && speed_ok;
  return d;
}

}  // namespace betamu::task
