// Plausibility and sensor fault detection (plausibility.hpp, docs/plausibility.md).
#include "betamu/core/plausibility.hpp"

#include <cmath>

#include "betamu/core/math.hpp"
#include "betamu/core/mu_estimator.hpp"
#include "betamu/core/speed.hpp"

namespace betamu::core {
namespace {

// Channel indices (the ExcludedInput bit order).
constexpr int kChYaw = 0, kChAy = 1, kChAx = 2, kChSteer = 3, kChWheel0 = 4, kChGround = 8;

// --- Physical rate and magnitude bounds ------------------------------------
// The in-plane specific force an accelerometer at the CG reads is the sum of
// the tire forces (plus drag) over the mass: |a| <= mu_peak g, and no road
// tire exceeds kMuMax (2.0, the largest friction the estimator admits; dry
// asphalt 1.0-1.2). Drag at 40 m/s adds ~0.5 m/s^2 and a 5 % grade or 3 deg
// bank ~0.5 m/s^2: both inside the margin between real tires (<= 1.3) and 2.
// So |a_x|, |a_y| <= kMuMax g = 19.6 m/s^2 at any slip and maneuver.
constexpr float kAccelAbsMax_mps2 = kMuMax * kGravity_mps2;
// Jerk: all four tires' force can change by at most the friction range in
// the time the tire builds force (relaxation length >= 0.1 m at <= 40 m/s:
// >= 2.5 ms) -- this bounds nothing useful; the binding limit is the
// actuators': brake pressure builds to 1 g in >= 100 ms (100 m/s^3) and a
// motor torque step of the whole drive (<= 0.5 g for this class of EV) in
// >= 10 ms. 400 m/s^3 (4 m/s^2 per 10 ms) bounds both with margin: no car
// gains 3 m/s^2 of acceleration in one 10 ms sample.
constexpr float kJerkMax_mps3 = 400.0f;
// Sensor noise and quantisation band of one step (6 sigma of the
// accelerometer noise 0.02-0.05 m/s^2 plus road-bump vibration), m/s^2.
constexpr float kAccelBand_mps2 = 0.5f;
// Yaw acceleration: the tire forces' yaw moment is at most
// kMuMax g m (max(l_f, l_r) + t/2) (lateral forces at the longer lever arm,
// longitudinal ones at half the track), so |d r/dt| <= that / I_z (computed
// in init from the vehicle; about 28 rad/s^2 for the default car: a one-period
// step above 0.30 rad/s fails).
constexpr float kYawBand_radps = 0.02f;  ///< noise band of one yaw-rate step, rad/s
// Steering: a steering robot's top handwheel rate is about 25 rad/s
// (1400 deg/s); a driver reaches 15 rad/s. Divided by the steering ratio.
constexpr float kHandwheelRateMax_radps = 25.0f;
constexpr float kSteerBand_rad = 0.005f;  ///< road-wheel angle noise band of one step, rad
// Wheel angular acceleration: J dw/dt = T_motor - F_x r - T_brake. The tire
// force is at most kMuMax times the wheel's load, and the load at most half
// the car's weight (all of one axle's on one wheel); a friction brake
// strong enough to lock the wheel on that road decelerates it by at most the
// same torque once the tire force no longer resists. So
// |dw/dt| <= (kMuMax g (m/2) r + |T_motor|) / J (about 3850 rad/s^2 for the
// default car: a wheel at 100 km/h needs >= 26 ms to stop).
constexpr float kWheelBand_radps = 0.5f;  ///< noise band of one wheel-speed step, rad/s
constexpr float kGroundBand_mps = 0.2f;   ///< noise band of one GROUND_SPEED step, m/s

// --- Cross-checks -------------------------------------------------------
// Four wheels "agree" when their CG speeds span at most this (the speed
// estimator's own tolerance of a reference against the integration).
constexpr float kAgreeAbs_mps = 0.3f;
constexpr float kAgreeRel = 0.03f;
// A wheel's CG speed and the vehicle's differ at free rolling by the slip of
// a drive force below kSlipForceShare of the weight (on the tire's linear
// slope 0.08 / 20 = 0.4 %, at most its peak slip of ~10 % on ice), the
// rolling-radius change under load (<= 1.5 %) and the lateral speed term the
// inverse neglects (|v_y sin(delta)| <= 0.2 m/s). A speed source off by more
// than kDisagreeAbs + kDisagreeRel |v| is implausible.
constexpr float kDisagreeAbs_mps = 0.5f;
constexpr float kDisagreeRel = 0.10f;
// Yaw rate against the kinematic yaw rate of each axle (the speed
// difference of its free-rolling wheels over the track): the wheels' slip
// difference below 2 % of the wheel load (<= 0.1 % on the linear slope) and
// the L/R rolling-radius difference under lateral load transfer (<= 1.5 %)
// bound |r - r_kin| by kYawKinAbs + kYawKinRel |v| / t.
constexpr float kYawKinAbs_radps = 0.03f;
constexpr float kYawKinRel = 0.02f;
constexpr float kFreeWheelShare = 0.05f;  ///< |T| / (r m g / 4) of a free-rolling wheel, 1
// LongAccel against the wheels: four agreeing wheels carrying less than the
// slip threshold's drive force change their mean CG speed by the integral of
// dv_x/dt = a_x + v_y r - g sin(grade) over any window: a_x - dv/dt is at
// most the grade (5 %: 0.49 m/s^2), v_y r (|beta| v |r| <= 0.4 m/s^2 in a
// 0.7 g lane change), the accelerometer's offset and pitch tilt (0.3 m/s^2)
// and the slip change of a friction brake applied evenly (four agreeing
// wheels: <= 0.1 m/s^2): kAxWheelTol over kAxWindow periods (0.2 s, so the
// wheels' 0.02 rad/s noise is 0.03 m/s^2).
constexpr float kAxWheelTol_mps2 = 1.3f;
// a_y = v (d beta/dt + r) on a flat road. In a quasi-steady state (yaw
// rate, steering and speed constant for kSteadyTime_s, several times the
// lateral dynamics' time constant) d beta/dt ~ 0; then a_y - v r is at most
// the bank (3 deg: 0.51 m/s^2), the roll tilt of the accelerometer (<= 5 deg
// at 1 g: 0.1 |a_y|), its offset (0.5 m/s^2) and the speed's and gyro's scale
// errors (5 %): kSteadyAyAbs + kSteadyAyRel |v r|.
constexpr float kSteadyAyAbs_mps2 = 1.5f;
constexpr float kSteadyAyRel = 0.15f;
constexpr float kSteadyTime_s = 1.0f;
constexpr float kSteadyYaw_radps = 0.02f;   ///< |r - r_lp| bound of the steady state, rad/s
constexpr float kSteadyDelta_rad = 0.005f;  ///< |delta - delta_lp|, rad
constexpr float kSteadySpeed_mps = 0.5f;    ///< |v - v_lp|, m/s
constexpr float kSteadyAx_mps2 = 1.0f;      ///< |a_x| bound of the steady state, m/s^2
constexpr float kSteadyLpTau_s = 0.3f;      ///< low-pass of the steady-state test, s
// Steering against yaw rate: r = v (delta - alpha_f + alpha_r) / L, and
// |alpha_f - alpha_r| stays below 0.35 rad (20 deg: far past the force peak
// of any road tire, 4-8 deg) unless the car spins, which the yaw rate shows.
constexpr float kSlipAngleRange_rad = 0.35f;
constexpr float kMinCheckSpeed_mps = 5.0f;  ///< the kinematic checks need speed, m/s
// a_y against v r integrated (the lateral-velocity bound). On a flat road
// the accelerometer at the CG reads a_y = dv_y/dt + v_x r exactly (no tire
// model, any slip, any maneuver), so over any window [t0, t1]
//   integral (a_y - v_x r) dt = v_y(t1) - v_y(t0),
// and v_y is bounded at each end: v_y = v_y,rear + l_r r with the rear
// axle's lateral speed |v_y,rear| = v |tan alpha_r| <= v tan(kSlipAngleRange)
// short of a spin (the same slip-angle range as the steering rule). A
// maneuver therefore cannot make the integral exceed
//   E = sum over both ends of (tan(kSlipAngleRange) v + l_r |r|),
// whatever it does in between, while a bias b of a_y (or b / v of the yaw
// rate) accumulates b T. The measured signals add, per unit time: the bank
// (3 deg: g sin = 0.51 m/s^2) and the accelerometer's offset (0.5 m/s^2),
// together kVyAbs; the roll tilt (5 deg/g: 0.09 |a_y|) and the
// accelerometer's scale error (5 %) on |a_y|, kVyRelAy; the gyro's and the
// speed estimate's scale errors (5 % each) and v - v_x = v (1 - cos beta)
// <= 6 % at 0.35 rad on |v r|, kVyRelVr; and at both ends a sensor latency
// of up to kVyLatency_s between the IMU and the speed shifts the integral
// by at most kVyLatency_s (|a_y| + |v r|). A bias is detected after
// T > E / (b - kVyAbs - ...): at 80 km/h on a straight (E = 16.4 m/s) a
// +5 m/s^2 a_y bias after 5.0 s, a +0.3 rad/s yaw-rate bias after 3.8 s; the
// window is at most kVyBlocks x kVyBlockTicks periods (10 s at 10 ms), so
// the smallest detected are 3.1 m/s^2 and 0.14 rad/s (docs/plausibility.md,
// "Detection limits"). The recorded drive uses 13 % of this bound at most.
constexpr float kVyAbs_mps2 = 0.51f + 0.5f;
constexpr float kVyRelAy = 0.09f + 0.05f;
constexpr float kVyRelVr = 0.05f + 0.05f + 0.061f;
constexpr float kVyLatency_s = 0.02f;
// Persistence of the cross-checks: 0.1 s (a 20 ms latency between two
// senders at 10 m/s^2 makes 0.2 m/s, inside every band; noise does not last).
constexpr std::uint32_t kPersistTicks = 10;
constexpr std::uint32_t kPersistSteadyTicks = 20;
constexpr std::uint32_t kTickMax = 1000000u;  ///< bound of every counter
constexpr std::uint32_t kStuckTicks = 15;        ///< identical samples of a stuck IMU or wheel value
constexpr std::uint32_t kStuckTicksGround = 50;  ///< identical samples of a stuck GROUND_SPEED
constexpr float kStuckSteer_rad = 0.01f;  ///< road-wheel angle change that must move yaw rate and a_y, rad
constexpr float kStuckSpeed_mps = 0.5f;   ///< speed change that must move a wheel speed or GROUND_SPEED, m/s

float wheel_y(const Params& p, int i) {
  const float t = i < 2 ? p.vehicle.track_front_m : p.vehicle.track_rear_m;
  return (i == 0 || i == 2) ? 0.5f * t : -0.5f * t;
}

float median3(float a, float b, float c) {
  return maxf(minf(a, b), minf(maxf(a, b), c));
}

void count(std::uint32_t& n, bool failing) {
  n = failing ? (n < kTickMax ? n + 1u : n) : 0u;
}

}  // namespace

void Plausibility::init(const Params& p, float dt_s) {
  p_ = &p;
  dt_ = dt_s;
  const float ticks = kReturn_s / maxf(dt_s, 1.0e-4f);
  return_ticks_ = static_cast<std::uint32_t>(ticks + 0.5f);
  if (return_ticks_ < 1u) return_ticks_ = 1u;
  accel_step_ = kJerkMax_mps3;
  const float lever = maxf(p.vehicle.cg_to_front_axle_m, p.vehicle.cg_to_rear_axle_m) +
                      0.5f * maxf(p.vehicle.track_front_m, p.vehicle.track_rear_m);
  yaw_step_ = kMuMax * kGravity_mps2 * p.vehicle.mass_kg * lever / maxf(p.vehicle.yaw_inertia_kgm2, 1.0f);
  const float ratio = maxf(p.vehicle.steering_ratio, 1.0f);
  steer_step_ = kHandwheelRateMax_radps / ratio;
  ground_rate_ = kAccelAbsMax_mps2;
  wheel_rate_base_ = kMuMax * kGravity_mps2 * 0.5f * p.vehicle.mass_kg * p.wheel.radius_m;
  reset();
}

void Plausibility::reset() {
  r_yaw_ = r_ax_ = r_steer_ = r_ground_ = Rate{};
  s_yaw_ = s_ay_ = s_ground_ = Stuck{};
  ax_int_ = 0.0f;
  for (Stuck& x : s_wheel_) x = Stuck{};
  for (Rate& r : r_wheel_) r = Rate{};
  for (int c = 0; c < kChannels; ++c) {
    since_fail_[c] = 0;
    failed_ever_[c] = false;
  }
  n_ground_ = n_yaw_ = n_ay_ = n_steer_ = n_ax_ = 0;
  ax_n_ = ax_pos_ = 0;
  for (int k = 0; k <= kAxWindow; ++k) ax_v_[k] = ax_a_[k] = 0.0f;
  for (std::uint32_t& n : n_wheel_) n = 0;
  steady_s_ = 0.0f;
  r_lp_ = d_lp_ = v_lp_ = 0.0f;
  lp_init_ = false;
  for (VyBlock& b : vy_) b = VyBlock{};
  vy_cur_ = VyBlock{};
  vy_n_ = vy_pos_ = vy_cur_ticks_ = 0;
  n_vy_ = 0;
  excluded_ = 0;
}

bool Plausibility::rate_fails(Rate& s, float x, bool ok, float rate_max, float band) const {
  if (!ok) {
    if (s.ticks < kTickMax) ++s.ticks;
    return false;
  }
  if (!s.have) {
    s.have = true;
    s.ref = x;
    s.ticks = 0;
    return false;
  }
  if (s.ticks < kTickMax) ++s.ticks;
  if (x == s.ref) {
    return false;  // held value: the allowance grows with the periods since the last change
  }
  const float allowed = rate_max * dt_ * static_cast<float>(s.ticks) + band;
  const bool bad = absf(x - s.ref) > allowed;
  s.ref = x;  // the next step is measured from this value, failed or not
  s.ticks = 0;
  return bad;
}

void Plausibility::fail(int channel) {
  since_fail_[channel] = 0;
  failed_ever_[channel] = true;
}

// What the cross-checks of one period share: the inputs in good standing,
// the wheels' CG speeds and whether the wheels roll free.
struct Plausibility::Cross {
  bool r_good = false, d_good = false;  ///< yaw rate, steering present and in good standing
  float r = 0.0f;                       ///< yaw rate if r_good, else 0, rad/s
  float delta = 0.0f;                   ///< road-wheel angle if d_good, else 0, rad
  float cos_delta = 1.0f;               ///< max(cos(delta), 0.5): the front wheels' projection, 1
  float vcg[4] = {};                    ///< each good wheel's speed moved to the CG, m/s
  bool w_good[4] = {};                  ///< wheel present and in good standing
  int n_good = 0;                       ///< how many wheels are good
  float weight_n = 0.0f;                ///< m g, N
  float drive_n = 0.0f;                 ///< sum of |K_t i| / r over the wheels, N
  bool torque_known = true;             ///< every motor current present
  bool wheel_free[4] = {};              ///< the wheel's torque below kFreeWheelShare of its load
  bool ax_good = false, ax_quiet = false, free_rolling = false;
  bool four_agree = false;              ///< four good wheels agreeing
  float wheel_ref = 0.0f;               ///< their mean CG speed, m/s
  float v = 0.0f;                       ///< speed estimate, m/s
  bool v_good = false;                  ///< it is valid and above kMinCheckSpeed_mps
};

bool Plausibility::good(int c) const { return !failed_ever_[c] || since_fail_[c] >= return_ticks_; }

std::uint16_t Plausibility::step(const Signals& in, float speed_mps, bool speed_ok) {
  for (int c = 0; c < kChannels; ++c) {
    if (since_fail_[c] < kTickMax) ++since_fail_[c];
  }
  // Which inputs were excluded before this period's checks (good(): the
  // cross-checks use only inputs in good standing).
  check_magnitudes_and_rates(in);
  check_stuck(in, speed_mps, speed_ok);
  Cross x;
  cross_inputs(in, speed_mps, speed_ok, x);
  check_ground_speed(in, x);
  check_one_wheel(in, x);
  check_long_accel(in, x);
  const bool yaw_confirmed = check_yaw_axles(in, x);
  check_ay_steady(in, x, yaw_confirmed);
  check_lateral_velocity(in, x);
  check_steering_yaw(in, x);

  std::uint16_t mask = 0;
  for (int c = 0; c < kChannels; ++c) {
    if (failed_ever_[c] && since_fail_[c] < return_ticks_) {
      mask = static_cast<std::uint16_t>(mask | (1u << c));
    }
  }
  excluded_ = mask;
  return mask;
}

void Plausibility::check_magnitudes_and_rates(const Signals& in) {
  // 1. Magnitudes.
  if (in.long_accel_ok && absf(in.long_accel_mps2) > kAccelAbsMax_mps2) fail(kChAx);
  if (in.lat_accel_ok && absf(in.lat_accel_mps2) > kAccelAbsMax_mps2) fail(kChAy);

  // 2. Rates (spikes, jumps, power-up and reboot zeros).
  if (rate_fails(r_ax_, in.long_accel_mps2, in.long_accel_ok, accel_step_, kAccelBand_mps2)) fail(kChAx);
  // No rate check on a_y: a real car's lateral accelerometer carries
  // vibration of +-6 m/s^2 from sample to sample (the recorded drive of
  // docs/plausibility.md: 1561 steps above 3 m/s^2 in 275 s).
  if (rate_fails(r_yaw_, in.yaw_rate_radps, in.yaw_rate_ok, yaw_step_, kYawBand_radps)) fail(kChYaw);
  if (rate_fails(r_steer_, in.delta_rad, in.steering_ok, steer_step_, kSteerBand_rad)) fail(kChSteer);
  if (rate_fails(r_ground_, in.ground_speed_mps, in.ground_speed_ok, ground_rate_, kGroundBand_mps)) {
    fail(kChGround);
  }
  const float jw = maxf(p_->wheel.inertia_kgm2, 1.0e-3f);
  for (int i = 0; i < 4; ++i) {
    const float tm = in.motor_current_ok[i] ? absf(wheel_torque_nm(in, i)) : 0.0f;
    // Without a measured motor torque the motor's share is bounded by the
    // same friction torque (a motor cannot turn a loaded wheel faster than
    // its grip lets it without the wheel spinning up freely at T/J): x2.
    const float rate = (in.motor_current_ok[i] ? wheel_rate_base_ + tm : 2.0f * wheel_rate_base_) / jw;
    if (rate_fails(r_wheel_[i], in.wheel_speed_radps[i], in.wheel_speed_ok[i], rate, kWheelBand_radps)) {
      fail(kChWheel0 + i);
    }
  }
}

namespace {

// One stuck-value test (Plausibility::check_stuck): the value repeats bit for
// bit for `limit` periods while the witness moved by more than
// witness_change.
template <typename Stuck>
bool stuck_fails(Stuck& s, bool moving, float x, bool ok, std::uint32_t limit, float witness, bool witness_ok,
                 float witness_change) {
  if (!ok || !moving || !witness_ok) {
    s.n = 0;
    s.have = false;
    return false;
  }
  if (s.have && x == s.value) {
    if (s.n < kTickMax) ++s.n;
  } else {
    s.n = 0;
    s.witness = witness;
  }
  s.value = x;
  s.have = true;
  // Once it fails, the witness is re-armed: the value fails again only if
  // the witness moves once more while it still repeats. (Kept at the
  // repeat's start, a witness that moved once and then held -- a clean,
  // noise-free input after garbage -- excluded the input forever.)
  const bool bad = s.n + 1u >= limit && absf(witness - s.witness) > witness_change;
  if (bad) s.witness = witness;
  return bad;
}

}  // namespace

void Plausibility::check_stuck(const Signals& in, float speed_mps, bool speed_ok) {
  // 2b. Stuck values: a sensor whose value repeats bit for bit for
  // kStuckTicks periods while a witness shows that it must have changed (a
  // sender that holds its value with a live counter). The witnesses are
  // physical: the yaw rate and a_y cannot stay constant while the road-wheel
  // angle moves by kStuckSteer_rad at speed (the yaw rate responds within
  // the lateral dynamics' ~0.1 s, and a real sensor's noise alone changes the
  // value by several quantisation steps every period: the recorded drive's
  // longest run of identical yaw-rate or a_y values is 5 periods); a wheel
  // speed cannot hold while the vehicle speed changes by kStuckSpeed_mps;
  // GROUND_SPEED (a GNSS held between its 10-20 Hz updates: 14 periods in
  // the recorded drive) cannot hold for kStuckTicksGround while the
  // integrated LongAccel changes by kStuckSpeed_mps. The steering angle
  // legitimately holds on a straight and in a steady corner and LongAccel
  // is checked against the wheels instead.
  const bool moving = speed_ok && finite(speed_mps) && absf(speed_mps) > kMinCheckSpeed_mps;
  if (in.long_accel_ok) {
    ax_int_ = clampf(ax_int_ + in.long_accel_mps2 * dt_, -1.0e4f, 1.0e4f);
  }
  const float delta_w = in.delta_rad;
  if (stuck_fails(s_yaw_, moving, in.yaw_rate_radps, in.yaw_rate_ok, kStuckTicks, delta_w, in.steering_ok,
                  kStuckSteer_rad)) {
    fail(kChYaw);
  }
  if (stuck_fails(s_ay_, moving, in.lat_accel_mps2, in.lat_accel_ok, kStuckTicks, delta_w, in.steering_ok,
                  kStuckSteer_rad)) {
    fail(kChAy);
  }
  for (int i = 0; i < 4; ++i) {
    if (stuck_fails(s_wheel_[i], moving, in.wheel_speed_radps[i], in.wheel_speed_ok[i], kStuckTicks, speed_mps,
                    true, kStuckSpeed_mps)) {
      fail(kChWheel0 + i);
    }
  }
  if (stuck_fails(s_ground_, moving, in.ground_speed_mps, in.ground_speed_ok, kStuckTicksGround, ax_int_,
                  in.long_accel_ok, kStuckSpeed_mps)) {
    fail(kChGround);
  }
}

void Plausibility::cross_inputs(const Signals& in, float speed_mps, bool speed_ok, Cross& x) const {
  // 3. Cross-checks between the speed sources, with the wheels' CG speeds.
  x.r_good = in.yaw_rate_ok && good(kChYaw);
  x.d_good = in.steering_ok && good(kChSteer);
  const float r = x.r_good ? in.yaw_rate_radps : 0.0f;
  const float delta = x.d_good ? in.delta_rad : 0.0f;
  x.r = r;
  x.delta = delta;
  const float R = p_->wheel.radius_m;
  // cos and sin of the steering angle once a period, for both front wheels
  // and the yaw check (libm calls of about 30 instructions each on the ECU,
  // tools/ecu-profile).
  const float cd = maxf(std::cos(delta), 0.5f);
  const float sd = std::sin(delta);
  x.cos_delta = cd;
  for (int i = 0; i < 4; ++i) {
    x.w_good[i] = in.wheel_speed_ok[i] && good(kChWheel0 + i);
    if (!x.w_good[i]) continue;
    ++x.n_good;
    const float vw = in.wheel_speed_radps[i] * R;
    if (i < 2) {
      x.vcg[i] = (vw - r * p_->vehicle.cg_to_front_axle_m * sd) / cd + r * wheel_y(*p_, i);
    } else {
      x.vcg[i] = vw + r * wheel_y(*p_, i);
    }
  }
  // Free rolling: the measured drive force below the slip threshold and no
  // braking or driving the accelerometer sees.
  x.weight_n = p_->vehicle.mass_kg * kGravity_mps2;
  for (int i = 0; i < 4; ++i) {
    const float t = in.motor_current_ok[i] ? wheel_torque_nm(in, i) : 0.0f;
    x.torque_known = x.torque_known && in.motor_current_ok[i];
    x.drive_n += absf(t) / R;
    x.wheel_free[i] = in.motor_current_ok[i] && absf(t) / R < kFreeWheelShare * 0.25f * x.weight_n;
  }
  x.ax_good = in.long_accel_ok && good(kChAx);
  x.ax_quiet = x.ax_good && absf(in.long_accel_mps2) < kSlipForceShare * kGravity_mps2;
  x.free_rolling = x.ax_quiet && (!x.torque_known || x.drive_n < kSlipForceShare * x.weight_n);

  if (x.n_good == 4) {
    float lo = x.vcg[0], hi = x.vcg[0];
    for (int i = 1; i < 4; ++i) {
      lo = minf(lo, x.vcg[i]);
      hi = maxf(hi, x.vcg[i]);
    }
    x.wheel_ref = 0.25f * (x.vcg[0] + x.vcg[1] + x.vcg[2] + x.vcg[3]);
    x.four_agree = hi - lo <= kAgreeAbs_mps + kAgreeRel * absf(x.wheel_ref);
  }
  x.v = speed_mps;
  x.v_good = speed_ok && finite(x.v) && x.v > kMinCheckSpeed_mps;
}

void Plausibility::check_ground_speed(const Signals& in, const Cross& x) {
  // GROUND_SPEED against four agreeing free-rolling wheels.
  const bool active = x.free_rolling && x.four_agree && in.ground_speed_ok && good(kChGround);
  const bool bad = active && absf(in.ground_speed_mps - x.wheel_ref) >
                                 kDisagreeAbs_mps + kDisagreeRel * absf(x.wheel_ref);
  count(n_ground_, bad);
  if (n_ground_ >= kPersistTicks) fail(kChGround);
}

void Plausibility::check_one_wheel(const Signals& in, const Cross& x) {
  // One wheel against the three others that agree with each other.
  if (!(x.n_good >= 3 && x.free_rolling)) {
    for (std::uint32_t& n : n_wheel_) n = 0;
    return;
  }
  const float R = p_->wheel.radius_m;
  for (int i = 0; i < 4; ++i) {
    float o[3];
    int k = 0;
    bool all = true;
    for (int j = 0; j < 4; ++j) {
      if (j == i) continue;
      all = all && x.w_good[j];
      o[k++] = x.vcg[j];
    }
    bool bad = false;
    if (all && in.wheel_speed_ok[i]) {
      const float lo = minf(o[0], minf(o[1], o[2]));
      const float hi = maxf(o[0], maxf(o[1], o[2]));
      const float med = median3(o[0], o[1], o[2]);
      const float vi = x.w_good[i] ? x.vcg[i] : in.wheel_speed_radps[i] * R + x.r * wheel_y(*p_, i);
      bad = hi - lo <= kAgreeAbs_mps + kAgreeRel * absf(med) &&
            absf(vi - med) > kDisagreeAbs_mps + kDisagreeRel * absf(med);
    }
    count(n_wheel_[i], bad);
    if (n_wheel_[i] >= kPersistTicks) fail(kChWheel0 + i);
  }
}

void Plausibility::check_long_accel(const Signals& in, const Cross& x) {
  // LongAccel against the change of the four agreeing wheels' speed.
  const bool active = x.four_agree && x.torque_known && x.drive_n < kSlipForceShare * x.weight_n &&
                      in.long_accel_ok && good(kChAx);
  if (!active) {
    ax_n_ = 0;
    ax_pos_ = 0;
    count(n_ax_, false);
  } else {
    // Ring of the last kAxWindow + 1 wheel speeds and accelerations.
    ax_v_[ax_pos_] = x.wheel_ref;
    ax_a_[ax_pos_] = in.long_accel_mps2;
    const int newest = ax_pos_;
    ax_pos_ = (ax_pos_ + 1) % (kAxWindow + 1);
    if (ax_n_ < kAxWindow + 1) ++ax_n_;
    bool bad = false;
    if (ax_n_ == kAxWindow + 1) {
      const int oldest = ax_pos_;  // the slot written kAxWindow periods ago
      // Trapezoidal integral of a_x over the window.
      // The ring index steps with a wrap instead of two divisions a sample
      // (the sums are the same, term for term: about 270 instructions less
      // per period on the ECU, tools/ecu-profile).
      float integral = 0.0f;
      int i0 = oldest;
      float a0 = ax_a_[i0];
      for (int k = 0; k < kAxWindow; ++k) {
        const int i1 = i0 == kAxWindow ? 0 : i0 + 1;  // (i0 + 1) mod (kAxWindow + 1)
        const float a1 = ax_a_[i1];
        integral += 0.5f * (a0 + a1) * dt_;
        i0 = i1;
        a0 = a1;
      }
      const float dv = ax_v_[newest] - ax_v_[oldest];
      const float window_s = static_cast<float>(kAxWindow) * dt_;
      bad = absf(integral - dv) > kAxWheelTol_mps2 * window_s;
    }
    count(n_ax_, bad);
  }
  if (n_ax_ >= kPersistTicks) fail(kChAx);
}

bool Plausibility::check_yaw_axles(const Signals& in, const Cross& x) {
  // Yaw rate against both axles' kinematic yaw rates (which agree). Returns
  // whether the axles confirm the yaw rate.
  bool yaw_confirmed = false;
  const bool front = x.w_good[0] && x.w_good[1] && x.wheel_free[0] && x.wheel_free[1];
  const bool rear = x.w_good[2] && x.w_good[3] && x.wheel_free[2] && x.wheel_free[3];
  bool bad = false;
  if (front && rear && x.v_good && in.yaw_rate_ok && x.ax_quiet) {
    const float R = p_->wheel.radius_m;
    const float tf = maxf(p_->vehicle.track_front_m, 0.1f);
    const float tr = maxf(p_->vehicle.track_rear_m, 0.1f);
    const float rk_f = (in.wheel_speed_radps[1] - in.wheel_speed_radps[0]) * R / (tf * x.cos_delta);
    const float rk_r = (in.wheel_speed_radps[3] - in.wheel_speed_radps[2]) * R / tr;
    const float tol = kYawKinAbs_radps + kYawKinRel * absf(x.v) / minf(tf, tr);
    const bool axles_agree = absf(rk_f - rk_r) <= tol;
    const float g = in.yaw_rate_radps;
    bad = axles_agree && absf(g - rk_f) > tol && absf(g - rk_r) > tol;
    yaw_confirmed = axles_agree && !bad && absf(g - rk_r) <= tol;
  }
  count(n_yaw_, bad);
  if (n_yaw_ >= kPersistTicks) fail(kChYaw);
  return yaw_confirmed;
}

void Plausibility::check_ay_steady(const Signals& in, const Cross& x, bool yaw_confirmed) {
  // a_y against v r in a quasi-steady state.
  const float v = x.v, r = x.r, delta = x.delta;
  const bool ay_good = in.lat_accel_ok && good(kChAy);
  const bool have = x.v_good && x.r_good && ay_good && x.d_good;
  if (have) {
    const float k = tau_coeff(kSteadyLpTau_s, dt_);
    if (!lp_init_) {
      r_lp_ = r;
      d_lp_ = delta;
      v_lp_ = v;
      lp_init_ = true;
    }
    r_lp_ += k * (r - r_lp_);
    d_lp_ += k * (delta - d_lp_);
    v_lp_ += k * (v - v_lp_);
    const bool steady_now = absf(r - r_lp_) < kSteadyYaw_radps && absf(delta - d_lp_) < kSteadyDelta_rad &&
                            absf(v - v_lp_) < kSteadySpeed_mps &&
                            (!x.ax_good || absf(in.long_accel_mps2) < kSteadyAx_mps2);
    steady_s_ = steady_now ? minf(steady_s_ + dt_, 100.0f) : 0.0f;
  } else {
    lp_init_ = false;
    steady_s_ = 0.0f;
  }
  const bool bad = have && steady_s_ >= kSteadyTime_s &&
                   absf(in.lat_accel_mps2 - v * r) > kSteadyAyAbs_mps2 + kSteadyAyRel * absf(v * r);
  count(n_ay_, bad);
  if (n_ay_ >= kPersistSteadyTicks) {
    // The yaw rate confirmed by the wheels: the accelerometer is wrong;
    // otherwise the two cannot be told apart and both are excluded.
    fail(kChAy);
    if (!yaw_confirmed) fail(kChYaw);
    n_ay_ = 0;
  }
}

void Plausibility::check_lateral_velocity(const Signals& in, const Cross& x) {
  // a_y against v r integrated: the lateral-velocity bound (derived at
  // kVyAbs_mps2). Any window ending now that starts at a block boundary of
  // the last kVyBlocks blocks.
  const float v = x.v, r = x.r;
  const bool ay_good = in.lat_accel_ok && good(kChAy);
  const bool have = x.v_good && x.r_good && ay_good;
  bool bad = false;
  if (!have) {
    vy_n_ = vy_pos_ = vy_cur_ticks_ = 0;
    vy_cur_ = VyBlock{};
  } else {
    const float ay = in.lat_accel_mps2;
    const float vr = v * r;
    const float end = std::tan(kSlipAngleRange_rad) * v + p_->vehicle.cg_to_rear_axle_m * absf(r) +
                      kVyLatency_s * (absf(ay) + absf(vr));
    // (The block's first period lies inside its integral: its start bound
    // adds that period's |a_y - v r| dt.)
    if (vy_cur_ticks_ == 0) vy_cur_.start = end + absf(ay - vr) * dt_;
    vy_cur_.res += (ay - vr) * dt_;
    vy_cur_.dist += (kVyAbs_mps2 + kVyRelAy * absf(ay) + kVyRelVr * absf(vr)) * dt_;
    ++vy_cur_ticks_;
    // Windows from the start of each stored block (newest first) and of
    // the current one to now.
    float res = vy_cur_.res, dist = vy_cur_.dist;
    bad = absf(res) > vy_cur_.start + end + dist;
    int j = vy_pos_;  // the ring index, stepped back with a wrap (no division a block)
    for (int k = 0; k < vy_n_ && !bad; ++k) {
      j = j == 0 ? kVyBlocks - 1 : j - 1;  // (vy_pos_ + kVyBlocks - 1 - k) mod kVyBlocks
      const VyBlock& b = vy_[j];
      res += b.res;
      dist += b.dist;
      bad = absf(res) > b.start + end + dist;
    }
    if (vy_cur_ticks_ >= kVyBlockTicks) {
      vy_[vy_pos_] = vy_cur_;
      vy_pos_ = (vy_pos_ + 1) % kVyBlocks;
      if (vy_n_ < kVyBlocks) ++vy_n_;
      vy_cur_ = VyBlock{};
      vy_cur_ticks_ = 0;
    }
  }
  count(n_vy_, bad);
  if (n_vy_ >= kPersistTicks) {
    // A bias b of a_y and one of b / v of the yaw rate integrate alike, and
    // the axles confirm the yaw rate only to within their tolerance (0.3
    // rad/s at 80 km/h, v times that is more than any bias this rule
    // sees): the two cannot be told apart, both are excluded.
    fail(kChAy);
    fail(kChYaw);
    n_vy_ = 0;
    vy_n_ = vy_pos_ = vy_cur_ticks_ = 0;
    vy_cur_ = VyBlock{};
  }
}

void Plausibility::check_steering_yaw(const Signals& in, const Cross& x) {
  // Steering against yaw rate.
  const float L = p_->vehicle.cg_to_front_axle_m + p_->vehicle.cg_to_rear_axle_m;
  const bool bad = x.v_good && x.r_good && in.steering_ok && good(kChSteer) &&
                   absf(in.delta_rad - L * x.r / x.v) > kSlipAngleRange_rad;
  count(n_steer_, bad);
  if (n_steer_ >= kPersistSteadyTicks) fail(kChSteer);
}

}  // namespace betamu::core
