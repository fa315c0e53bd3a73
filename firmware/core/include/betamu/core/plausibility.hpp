// Plausibility and sensor fault detection: the last line of defence behind
// the frame checks (an 8-bit CRC and a 4-bit counter let one random frame in
// 256 through). Each period it checks the range-checked inputs against
// physics and against each other and names the inputs it excludes; the
// estimator then treats an excluded input as missing ("validate ->
// plausibility -> offsets -> ..." in Estimator::step). The rules, their
// bounds and the detection limits are in docs/plausibility.md.
//
// Every threshold is a bound that holds at any slip and any maneuver of a
// road vehicle (derived next to each constant in plausibility.cpp), so
// ordinary limit handling, mu steps, bank, grade, roll tilt, latency and the
// sensor offsets and scale errors of docs/plausibility.md raise no alarm.
//
// An input that fails a check is excluded at once and returns after
// kReturnTicks consecutive periods in which no check failed (hysteresis
// kReturn_s = 0.5 s). Counting periods, not time, makes the rule independent
// of the tick time base. No heap, bounded loops, single precision.
#pragma once

#include <cstdint>

#include "betamu/core/signals.hpp"
#include "betamu/params.hpp"

namespace betamu::core {

/// Bits of Plausibility::excluded() and EstimatorOutputs::excluded_inputs.
enum ExcludedInput : std::uint16_t {
  kExYawRate = 1u << 0,      ///< yaw rate (FaultCode 10)
  kExLatAccel = 1u << 1,     ///< lateral acceleration (FaultCode 11)
  kExLongAccel = 1u << 2,    ///< longitudinal acceleration (FaultCode 12)
  kExSteering = 1u << 3,     ///< steering angle (FaultCode 13)
  kExWheelFL = 1u << 4,      ///< wheel speed FL (FaultCode 14); FR, RL, RR are the next bits
  kExGroundSpeed = 1u << 8,  ///< GROUND_SPEED (FaultCode 15)
};
inline constexpr std::uint16_t kExWheelAny = static_cast<std::uint16_t>(0xFu << 4);
inline constexpr std::uint16_t kExWheel(int i) { return static_cast<std::uint16_t>(1u << (4 + i)); }

/// The hysteresis: an excluded input returns after this many consecutive
/// periods without a failed check (0.5 s at the default 10 ms period; the
/// count is derived from observer.period_ms in init()).
inline constexpr float kReturn_s = 0.5f;

class Plausibility {
 public:
  /// p is referenced, not copied: it must outlive this object (the
  /// estimator's one parameter set; a temporary is refused).
  void init(const Params& p, float dt_s);
  void init(const Params&& p, float dt_s) = delete;
  void reset();
  /// One period on the validated signals (signals.hpp: the *_ok flags
  /// include the Valid bit, freshness and the range checks of
  /// input_limits.hpp) and the speed estimate of the previous period (m/s,
  /// whether it is valid); returns the excluded-input mask (ExcludedInput
  /// bits). The wheel torques are K_t times the motor currents.
  std::uint16_t step(const Signals& in, float speed_mps, bool speed_ok);
  std::uint16_t excluded() const { return excluded_; }

 private:
  /// Rate check of one signal: the change since its last different value
  /// against the largest physical rate times the periods elapsed since, plus
  /// the noise and quantisation band (a sender that holds its value between
  /// updates is not a step).
  struct Rate {
    float ref = 0.0f;        ///< last different value
    std::uint32_t ticks = 0; ///< periods since it
    bool have = false;
  };
  /// A value that repeats bit for bit (a stuck sender with a live counter).
  struct Stuck {
    float value = 0.0f;
    float witness = 0.0f;  ///< the witness signal when the value began to repeat
    std::uint32_t n = 0;   ///< repetitions so far
    bool have = false;
  };
  Stuck s_yaw_, s_ay_, s_ground_, s_wheel_[4];
  float ax_int_ = 0.0f;  ///< running integral of LongAccel (the GROUND_SPEED witness), m/s
  bool rate_fails(Rate& s, float x, bool ok, float rate_max, float band) const;
  /// Wheel i's motor torque K_t i, N m (meaningful where in.motor_current_ok[i]).
  float wheel_torque_nm(const Signals& in, int i) const {
    return p_->wheel.motor_torque_constant_nm_per_a * in.motor_current_a[i];
  }
  void fail(int channel);
  /// Not excluded before this point of the period (the cross-checks use
  /// only inputs in good standing).
  bool good(int channel) const;

  // The checks of one period, in the order step() runs them (each group of
  // docs/plausibility.md, "Rules and their bounds").
  struct Cross;  ///< what the cross-checks share (plausibility.cpp)
  void check_magnitudes_and_rates(const Signals& in);
  void check_stuck(const Signals& in, float speed_mps, bool speed_ok);
  void cross_inputs(const Signals& in, float speed_mps, bool speed_ok, Cross& x) const;
  void check_ground_speed(const Signals& in, const Cross& x);
  void check_one_wheel(const Signals& in, const Cross& x);
  void check_long_accel(const Signals& in, const Cross& x);
  bool check_yaw_axles(const Signals& in, const Cross& x);  ///< returns: the axles confirm the yaw rate
  void check_ay_steady(const Signals& in, const Cross& x, bool yaw_confirmed);
  void check_lateral_velocity(const Signals& in, const Cross& x);
  void check_steering_yaw(const Signals& in, const Cross& x);

  const Params* p_ = nullptr;  ///< the parameters given to init (not owned, never written)
  float dt_ = 0.01f;
  std::uint32_t return_ticks_ = 50;
  float accel_step_ = 0.0f, yaw_step_ = 0.0f, steer_step_ = 0.0f;  ///< rates, unit/s
  float ground_rate_ = 0.0f, wheel_rate_base_ = 0.0f;              ///< rates, unit/s
  Rate r_yaw_, r_ax_, r_steer_, r_ground_, r_wheel_[4];
  /// Per channel (the ExcludedInput bit order: yaw, ay, ax, steering, 4
  /// wheels, ground): periods since the last failed check; excluded while
  /// below return_ticks_.
  static constexpr int kChannels = 9;
  std::uint32_t since_fail_[kChannels] = {};
  bool failed_ever_[kChannels] = {};
  // Persistence of the cross-checks (periods in a row the check failed).
  std::uint32_t n_ground_ = 0, n_wheel_[4] = {}, n_yaw_ = 0, n_ay_ = 0, n_steer_ = 0;
  // LongAccel against the wheels: the last kAxWindow + 1 periods.
  static constexpr int kAxWindow = 20;
  float ax_v_[kAxWindow + 1] = {};  ///< mean CG speed of the four wheels, m/s
  float ax_a_[kAxWindow + 1] = {};  ///< LongAccel, m/s^2
  int ax_n_ = 0, ax_pos_ = 0;
  std::uint32_t n_ax_ = 0;
  // Quasi-steady state for the a_y = v r check.
  float steady_s_ = 0.0f;
  float r_lp_ = 0.0f, d_lp_ = 0.0f, v_lp_ = 0.0f;
  bool lp_init_ = false;
  // Lateral-velocity bound of a_y - v r (plausibility.cpp, rule "a_y vs v r
  // integrated"): blocks of kVyBlockTicks periods, the last kVyBlocks of them.
  static constexpr int kVyBlockTicks = 10;
  static constexpr int kVyBlocks = 100;
  struct VyBlock {
    float res = 0.0f;    ///< integral of (a_y - v r) over the block, m/s
    float dist = 0.0f;   ///< integral of the disturbance bound over the block, m/s
    float start = 0.0f;  ///< bound of |v_y| plus the latency term at the block's start, m/s
  };
  VyBlock vy_[kVyBlocks] = {};
  VyBlock vy_cur_{};
  int vy_n_ = 0, vy_pos_ = 0, vy_cur_ticks_ = 0;
  std::uint32_t n_vy_ = 0;
  std::uint16_t excluded_ = 0;
};

}  // namespace betamu::core
