// betamu ECU self-test and benchmark, run under QEMU (mps2-an386, Cortex-M4F)
// with semihosting: checks the compiled-in parameters, the CAN codec and the
// estimator on the target's own compiler and FPU, steps the estimator over a
// deterministic synthetic drive through the full CAN chain, prints the cost
// per step (SysTick under -icount shift=0: instructions) and the peak stack
// use, and exits 0 when everything passed, 1 otherwise. The frames go through
// the control task the ECU runs (betamu::task::ControlTask); the estimator's
// own cost is measured on a second estimator fed the inputs the task derived.
#include <cmath>
#include <cstdint>
#include <cstring>

#include "betamu/build_params.hpp"
#include "driver_tests.hpp"
#include "betamu/core/estimator.hpp"
#include "betamu/params.hpp"
#include "betamu/params_hash.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/rx_check.hpp"
#include "betamu/task/control_task.hpp"
#include "betamu/task/sw_version.hpp"
#include "cycle_counter.hpp"
#include "ecu_test.hpp"
#include "frame_buffer.hpp"
#include "semihosting.hpp"
#include "startup.hpp"
#include "synthetic_drive.hpp"

#ifndef BETAMU_ECU_STEPS
#define BETAMU_ECU_STEPS 2000
#endif
#ifndef BETAMU_ECU_DEFAULT_VEHICLE
#define BETAMU_ECU_DEFAULT_VEHICLE 0
#endif

namespace {

using betamu::kBuildParams;
using betamu::ecu::Context;
using betamu::ecu::CycleCounter;
using betamu::ecu::Line;

// The parameters are constant data fixed at build time: usable in constant
// expressions, nothing parsed at run time.
static_assert(kBuildParams.vehicle.mass_kg > 0.0f, "kBuildParams must be a constant expression");
static_assert(kBuildParams.observer.period_ms >= 1u, "period_ms out of range");

constexpr std::uint32_t kSteps = BETAMU_ECU_STEPS;

struct Cost {
  std::uint64_t estimator_ticks = 0;
  std::uint32_t estimator_max_ticks = 0;
  std::uint32_t steps = 0;
};
Cost g_cost;

betamu::core::Estimator g_estimator;

/// The self-test's check of what the one output guard (core::guard_outputs,
/// the last act of Estimator::step) promises: every float finite. A check,
/// not a guard: nothing is replaced.
bool all_finite(const betamu::core::EstimatorOutputs& o) {
  bool ok = std::isfinite(o.beta_rad) && std::isfinite(o.yaw_rate_est_radps) &&
            std::isfinite(o.alpha_front_rad) && std::isfinite(o.alpha_rear_rad) &&
            std::isfinite(o.mu) && std::isfinite(o.mu_confidence) && std::isfinite(o.speed_mps) &&
            std::isfinite(o.yaw_moment_nm) && std::isfinite(o.mu_model) &&
            std::isfinite(o.mu_lower_bound) && std::isfinite(o.mu_uncertainty) &&
            std::isfinite(o.cornering_scale);
  for (int w = 0; w < 4; ++w) {
    ok = ok && std::isfinite(o.fx_n[w]) && std::isfinite(o.fz_n[w]);
  }
  return ok;
}

// --- compiled-in parameters -------------------------------------------------

void test_build_params_in_schema(Context& ctx) {
  const betamu::Params& p = kBuildParams;
  ECU_CHECK(ctx, p.name[0] != '\0');
  ECU_CHECK(ctx, std::memchr(p.name, '\0', sizeof(p.name)) != nullptr);
  // Every float finite and inside its schema range, every integer in range.
#define BETAMU_ECU_CHECK_F(s, k, m, req, def, lo, lox, hi, hix, unit, doc)      \
  ECU_CHECK(ctx, std::isfinite(p.m) && ((lox) ? p.m > (lo) : p.m >= (lo)) && \
                     ((hix) ? p.m < (hi) : p.m <= (hi)));
#define BETAMU_ECU_CHECK_U(s, k, m, req, def, lo, hi, unit, doc) \
  ECU_CHECK(ctx, p.m >= (lo) && p.m <= (hi));
  BETAMU_FLOAT_PARAMS(BETAMU_ECU_CHECK_F)
  BETAMU_UINT_PARAMS(BETAMU_ECU_CHECK_U)
#undef BETAMU_ECU_CHECK_F
#undef BETAMU_ECU_CHECK_U
  ECU_CHECK(ctx, p.inputs.ground_speed || p.inputs.wheel_speeds);
}

static_assert(betamu::config_hash(kBuildParams) == betamu::kBuildConfigHash,
              "the build-time configuration hash is FNV-1a-64 of the compiled-in parameters");

void test_build_params_default_vehicle(Context& ctx) {
#if BETAMU_ECU_DEFAULT_VEHICLE
  // Built from config/vehicles/compact-4wm-ev.toml: every key has the value
  // docs/vehicle-file.md fixes, bit for bit (the configuration hash covers
  // every parameter byte).
  const betamu::Params& p = kBuildParams;
  ECU_CHECK(ctx, std::strcmp(p.name, "compact-4wm-ev") == 0);
  ECU_CHECK(ctx, p.vehicle.mass_kg == 1400.0f);
  ECU_CHECK(ctx, p.tire.cornering_stiffness_rear_n_per_rad == 42000.0f);
  // The default vehicle's configuration hash (docs/configuration.md), the
  // build-time value and the one the target computes.
  ECU_CHECK(ctx, betamu::kBuildConfigHash == 0x20ad6af2f8d4caeeull);
  ECU_CHECK(ctx, betamu::config_hash(p) == 0x20ad6af2f8d4caeeull);
#else
  // Another vehicle file: only its consistency can be checked here.
  ECU_CHECK(ctx, kBuildParams.vehicle.cg_to_front_axle_m + kBuildParams.vehicle.cg_to_rear_axle_m >
                     0.0f);
#endif
}

// --- CAN codec on the target ------------------------------------------------
namespace proto = betamu::protocol;

void test_crc_check_value(Context& ctx) {
  const std::uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  ECU_CHECK(ctx, proto::crc8_sae_j1850(text, 9u) == 0x4Bu);
}

void test_codec_round_trip(Context& ctx) {
  proto::ImuSignals s;
  s.yaw_rate_radps = -0.12346f;
  s.lat_accel_mps2 = 3.2104f;
  s.long_accel_mps2 = -1.0f;
  s.yaw_rate_valid = true;
  s.lat_accel_valid = true;
  s.long_accel_valid = false;
  proto::CanFrame f;
  proto::pack_imu(s, 17u, f);
  ECU_CHECK(ctx, f.id == proto::kIdImu && f.len == 8u);
  ECU_CHECK(ctx, proto::frame_counter(f) == 1u);  // 17 mod 16
  ECU_CHECK(ctx, f.data[7] == proto::frame_crc(f.id, f.data));
  // -0.12346 / 0.0001 = -1234.6 rounds to -1235 = 0xFB2D (little endian).
  ECU_CHECK(ctx, f.data[0] == 0x2Du && f.data[1] == 0xFBu);
  proto::ImuSignals u;
  ECU_CHECK(ctx, proto::unpack_imu(f, u));
  ECU_NEAR(ctx, u.yaw_rate_radps, -0.1235f, 1.0e-6f);
  ECU_NEAR(ctx, u.lat_accel_mps2, 3.210f, 1.0e-5f);
  ECU_NEAR(ctx, u.long_accel_mps2, -1.0f, 1.0e-5f);
  ECU_CHECK(ctx, u.yaw_rate_valid && u.lat_accel_valid && !u.long_accel_valid);
  // Saturation at the raw limits and the NaN rule (raw 0).
  ECU_CHECK(ctx, proto::encode_int16(1.0e9f, 0.001f) == 32767);
  ECU_CHECK(ctx, proto::encode_int16(-INFINITY, 0.001f) == -32768);
  ECU_CHECK(ctx, proto::encode_int16(NAN, 0.001f) == 0);
  ECU_CHECK(ctx, proto::encode_uint16(-5.0f, 0.001f) == 0u);
}

void test_rx_checks(Context& ctx) {
  proto::RxCheckTable table;
  proto::ImuSignals s;
  proto::CanFrame f;
  proto::pack_imu(s, 3u, f);
  ECU_CHECK(ctx, table.check(f, 1000u) == proto::RxVerdict::Accepted);
  ECU_CHECK(ctx, table.check(f, 11000u) == proto::RxVerdict::RepeatedCounter);
  proto::pack_imu(s, 4u, f);
  f.data[7] = static_cast<std::uint8_t>(f.data[7] ^ 0x01u);
  ECU_CHECK(ctx, table.check(f, 21000u) == proto::RxVerdict::BadCrc);
  proto::pack_imu(s, 6u, f);
  f.len = 7u;
  ECU_CHECK(ctx, table.check(f, 31000u) == proto::RxVerdict::BadDlc);
  f.len = 8u;
  ECU_CHECK(ctx, table.check(f, 31000u) == proto::RxVerdict::Accepted);
  const proto::RxCheckEntry& e = table.entry(proto::RxMsg::Imu);
  ECU_CHECK(ctx, e.accepted == 2u && e.lost_frames == 2u && e.crc_failures == 1u &&
                     e.counter_failures == 1u && e.dlc_failures == 1u);
  ECU_CHECK(ctx, !table.stale(proto::RxMsg::Imu, 61000u) && table.stale(proto::RxMsg::Imu, 61001u));
  ECU_CHECK(ctx, table.missing(proto::RxMsg::Steering, 0u));
}

// The sensor frames of one period, as the vehicle sends them: each signal of
// `s` packed with its Valid flag, frames of inputs the vehicle lacks left
// out. Returns the number of frames written to out (at most kMaxInputFrames).
constexpr std::uint32_t kMaxInputFrames = 7u;
std::uint32_t pack_input_frames(const betamu::core::EstimatorInputs& s, const betamu::Params& p,
                                std::uint8_t counter, proto::CanFrame* out) {
  std::uint32_t n = 0;
  proto::ImuSignals imu;
  imu.yaw_rate_radps = s.yaw_rate_radps;
  imu.lat_accel_mps2 = s.lat_accel_mps2;
  imu.long_accel_mps2 = s.long_accel_mps2;
  imu.yaw_rate_valid = s.yaw_rate_valid;
  imu.lat_accel_valid = s.lat_accel_valid;
  imu.long_accel_valid = s.long_accel_valid;
  proto::pack_imu(imu, counter, out[n++]);

  proto::SteeringSignals st;
  st.angle_rad = s.road_wheel_angle_rad * p.vehicle.steering_ratio;
  st.angle_valid = s.steering_valid;
  proto::pack_steering(st, counter, out[n++]);

  if (p.inputs.wheel_speeds) {
    for (int axle = 0; axle < 2; ++axle) {
      proto::WheelSpeedSignals ws;
      ws.left_radps = s.wheel_speed_radps[2 * axle];
      ws.right_radps = s.wheel_speed_radps[2 * axle + 1];
      ws.left_valid = s.wheel_speed_valid[2 * axle];
      ws.right_valid = s.wheel_speed_valid[2 * axle + 1];
      proto::pack_wheel_speed(axle == 0 ? proto::kIdWheelSpeedFront : proto::kIdWheelSpeedRear,
                              ws, counter, out[n++]);
    }
  }
  for (int axle = 0; axle < 2; ++axle) {
    if (motor_currents_sent(p.inputs, axle)) {
      proto::MotorCurrentSignals mc;
      mc.left_a = s.motor_current_a[2 * axle];
      mc.right_a = s.motor_current_a[2 * axle + 1];
      mc.left_valid = s.motor_current_valid[2 * axle];
      mc.right_valid = s.motor_current_valid[2 * axle + 1];
      proto::pack_motor_current(
          axle == 0 ? proto::kIdMotorCurrentFront : proto::kIdMotorCurrentRear, mc, counter,
          out[n++]);
    }
  }
  if (p.inputs.ground_speed) {
    proto::GroundSpeedSignals gs;
    gs.long_speed_mps = s.ground_speed_mps;
    gs.valid = s.ground_speed_valid;
    proto::pack_ground_speed(gs, counter, out[n++]);
  }
  return n;
}

// --- the vehicle's side of the bus, and the control task's sinks -------------

/// Checks every published frame: CRC, alive counter of each identifier, the
/// order BETA_MU, OBSERVER_STATE, FRICTION_DETAIL within each tick, and what
/// FRICTION_DETAIL carries (MuHeld only under MuIdentified); BETAMU_INFO only
/// right after a FRICTION_DETAIL, first after BETA_MU frame 1 and then after
/// every info_every-th (0: spacing not checked), with the build's version and
/// configuration hash.
class CheckingFrameSink final : public betamu::task::FrameSink {
 public:
  explicit CheckingFrameSink(std::uint32_t info_every_ticks) : info_every_(info_every_ticks) {}
  bool send(const proto::CanFrame& f) override {
    ++sent_;
    if (f.len != proto::kDlc || f.data[7] != proto::frame_crc(f.id, f.data)) {
      ++bad_;
    }
    if (f.id == proto::kIdBetamuInfo) {
      proto::BetamuInfoSignals s;
      const bool after_detail = next_slot_ == 0u && friction_detail_ == beta_mu_;
      const bool on_schedule = info_every_ == 0u ||  // 0: not checked
                               (info_ == 0u ? beta_mu_ == 1u : beta_mu_ == last_info_at_ + info_every_);
      if (!proto::unpack_betamu_info(f, s) || !after_detail || !on_schedule ||
          proto::frame_counter(f) != (info_ & 0x0Fu) ||
          s.version_major != betamu::task::kSwVersionMajor ||
          s.version_minor != betamu::task::kSwVersionMinor ||
          s.version_patch != betamu::task::kSwVersionPatch ||
          s.config_hash24 != (static_cast<std::uint32_t>(betamu::kBuildConfigHash) & 0xFFFFFFu)) {
        ++bad_info_;
      }
      last_info_at_ = beta_mu_;
      ++info_;
      return true;
    }
    std::uint32_t slot = 3u;  // position in the tick: 0, 1, 2; 3 not a periodic frame
    if (f.id == proto::kIdBetaMu) {
      slot = 0u;
      ++beta_mu_;
      if (!proto::unpack_beta_mu(f, last_)) {
        ++bad_;
      }
    } else if (f.id == proto::kIdObserverState) {
      slot = 1u;
      ++observer_state_;
    } else if (f.id == proto::kIdFrictionDetail) {
      slot = 2u;
      ++friction_detail_;
      if (!proto::unpack_friction_detail(f, last_detail_) ||
          (last_detail_.status.flags.mu_held && !last_.status.flags.mu_identified)) {
        ++bad_;
      }
    } else {
      ++other_;
    }
    if (slot < 3u) {
      const std::uint8_t c = proto::frame_counter(f);
      if (have_[slot] && c != proto::next_counter(last_counter_[slot])) {
        ++bad_counter_;
      }
      have_[slot] = true;
      last_counter_[slot] = c;
      if (slot != next_slot_) {
        ++bad_order_;
      }
      next_slot_ = (slot + 1u) % 3u;
    }
    return true;
  }
  std::uint32_t sent_ = 0;
  std::uint32_t bad_ = 0;
  std::uint32_t bad_counter_ = 0;
  std::uint32_t bad_order_ = 0;
  std::uint32_t beta_mu_ = 0;
  std::uint32_t observer_state_ = 0;
  std::uint32_t friction_detail_ = 0;
  std::uint32_t other_ = 0;
  std::uint32_t info_ = 0;
  std::uint32_t bad_info_ = 0;
  std::uint32_t info_every_ = 1;
  std::uint32_t last_info_at_ = 0;  ///< beta_mu_ at the last BETAMU_INFO
  bool have_[3] = {false, false, false};
  std::uint8_t last_counter_[3] = {0, 0, 0};
  std::uint32_t next_slot_ = 0;
  proto::BetaMuSignals last_;
  proto::FrictionDetailSignals last_detail_;
};

/// BETAMU_INFO's spacing in ticks of the build's period (1 s of tick time).
constexpr std::uint32_t kInfoEveryTicks =
    static_cast<std::uint32_t>(betamu::task::kInfoPeriodUs / (kBuildParams.observer.period_ms * 1000u));
static_assert(kInfoEveryTicks * kBuildParams.observer.period_ms * 1000u == betamu::task::kInfoPeriodUs,
              "the self-test's count of BETAMU_INFO frames needs a period that divides 1 s");
/// BETAMU_INFO frames in n ticks: ticks 0, kInfoEveryTicks, ...
constexpr std::uint32_t info_frames_in(std::uint32_t n) { return (n + kInfoEveryTicks - 1u) / kInfoEveryTicks; }

/// The vehicle's sensor frames of one period (pack_input_frames), with an
/// alive counter stepping by one, received 2 ms before the tick; the frames of
/// the RxMsg bits set in drop_mask are lost on the bus.
class VehicleBus {
 public:
  /// Loads this period's frames into rx(); returns how many reach the task.
  std::uint32_t deliver(const betamu::core::EstimatorInputs& raw, const betamu::Params& p,
                        std::uint32_t drop_mask) {
    proto::CanFrame all[kMaxInputFrames];
    const std::uint32_t n = pack_input_frames(raw, p, counter_, all);
    counter_ = proto::next_counter(counter_);
    rx_.clear();
    std::uint32_t m = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
      const std::uint32_t bit =
          1u << (static_cast<std::uint32_t>(proto::rx_msg_of(all[i].id)) & 31u);
      if ((drop_mask & bit) == 0u) {
        betamu::hal::TimedCanFrame f;
        f.frame = all[i];
        f.time_us = raw.time_us - 2000u + m * 50u;  // 50 us apart on the bus
        (void)rx_.push(f);
        ++m;
      }
    }
    return m;
  }
  betamu::ecu::FrameBuffer<kMaxInputFrames>& rx() { return rx_; }

 private:
  betamu::ecu::FrameBuffer<kMaxInputFrames> rx_;
  std::uint8_t counter_ = 0;
};

/// Frames the task rejected (CRC, counter, DLC) or did not know, since init.
std::uint32_t task_rejected(const betamu::task::ControlTask& task) {
  const betamu::task::TaskStatistics& st = task.stats();
  std::uint32_t rejected = st.unknown_frames;
  for (std::uint32_t i = 0; i < proto::kRxMsgCount; ++i) {
    rejected += st.rejected[i];
  }
  return rejected;
}

// The control task the ECU runs (static storage: it holds an estimator). The
// estimator tests use it as the CAN front end (receive checks, unpacking,
// input derivation) and step a second estimator on the inputs it derived, so
// that the estimator's own cost is measured apart.
betamu::task::ControlTask g_task;

// --- the estimator over the synthetic drive -----------------------------------

void test_estimator_drive(Context& ctx) {
  const betamu::Params& p = kBuildParams;
  // 8 m/s, 0.06 rad road-wheel amplitude, 4 s period: about 1.5 m/s^2 peak
  // lateral acceleration (the tires' linear range) and 0.02 rad peak beta.
  betamu::ecu::SyntheticDrive drive(p, 8.0f, 0.06f, 4.0f);
  g_task.init(p, nullptr);
  g_estimator.init(p);
  VehicleBus bus;
  CheckingFrameSink tx(kInfoEveryTicks);
  betamu::core::EstimatorInputs raw;
  betamu::core::EstimatorOutputs out;
  std::uint32_t non_finite = 0;
  std::uint32_t mu_out_of_range = 0;
  std::uint32_t differ_from_task = 0;
  float max_abs_beta = 0.0f;
  float max_abs_beta_true = 0.0f;
  std::uint32_t settled_steps = 0;
  std::uint32_t valid_steps = 0;
  float max_beta_error = 0.0f;  // rad
  float sum_beta_error = 0.0f;  // rad
  for (std::uint32_t k = 0; k < kSteps; ++k) {
    drive.next(raw);
    bus.deliver(raw, p, 0u);
    g_task.tick(raw.time_us, bus.rx(), tx, nullptr);
    const betamu::core::EstimatorInputs& in = g_task.last().inputs;
    const std::uint32_t t0 = CycleCounter::now();
    g_estimator.step(in, out);
    const std::uint32_t t1 = CycleCounter::now();
    const std::uint32_t est = CycleCounter::elapsed(t0, t1);
    g_cost.estimator_ticks += est;
    g_cost.estimator_max_ticks = est > g_cost.estimator_max_ticks ? est : g_cost.estimator_max_ticks;
    ++g_cost.steps;

    // The same estimator on the same inputs: the task's own, bit for bit.
    const betamu::core::EstimatorOutputs& task_out = g_task.last().outputs;
    if (!(out.beta_rad == task_out.beta_rad && out.mu == task_out.mu &&
          out.status.flags.beta_valid == task_out.status.flags.beta_valid)) {
      ++differ_from_task;
    }
    if (!all_finite(out)) {
      ++non_finite;
    }
    if (!(out.mu >= 0.05f && out.mu <= 2.0f)) {
      ++mu_out_of_range;
    }
    const float b = std::fabs(out.beta_rad);
    max_abs_beta = b > max_abs_beta ? b : max_abs_beta;
    // Against the single-track truth once the observer has settled (3 s).
    if (in.time_us > 3000000u) {
      ++settled_steps;
      const float bt = std::fabs(drive.truth().beta_rad);
      max_abs_beta_true = bt > max_abs_beta_true ? bt : max_abs_beta_true;
      if (out.status.flags.beta_valid) {
        ++valid_steps;
        const float e = std::fabs(out.beta_rad - drive.truth().beta_rad);
        max_beta_error = e > max_beta_error ? e : max_beta_error;
        sum_beta_error += e;
      }
    }
  }
  ECU_CHECK(ctx, g_cost.steps == kSteps);
  ECU_CHECK(ctx, non_finite == 0u);
  ECU_CHECK(ctx, mu_out_of_range == 0u);
  ECU_CHECK(ctx, max_abs_beta < 1.6f);
  ECU_CHECK(ctx, differ_from_task == 0u);
  ECU_CHECK(ctx, task_rejected(g_task) == 0u);
  ECU_CHECK(ctx, tx.beta_mu_ == kSteps && tx.friction_detail_ == kSteps && tx.bad_ == 0u &&
                     tx.bad_order_ == 0u && tx.bad_info_ == 0u && tx.info_ == info_frames_in(kSteps));
  Line().str("RESULT steps=").u64(kSteps).str(" beta_rad=").fixed(out.beta_rad, 5)
      .str(" beta_true_rad=").fixed(drive.truth().beta_rad, 5).str(" mu=").fixed(out.mu, 3)
      .str(" beta_valid=").u64(out.status.flags.beta_valid ? 1u : 0u).str(" max_abs_beta_rad=")
      .fixed(max_abs_beta, 5).flush();
  const float mean_beta_error =
      valid_steps > 0u ? sum_beta_error / static_cast<float>(valid_steps) : 0.0f;
  Line().str("RESULT after 3 s: beta_valid in ").u64(valid_steps).str(" of ").u64(settled_steps)
      .str(" steps, |beta - beta_true| mean ").fixed(mean_beta_error, 5).str(" rad, max ")
      .fixed(max_beta_error, 5).str(" rad; max |beta_true| ").fixed(max_abs_beta_true, 5)
      .str(" rad").flush();
}

// Untrusted inputs: every signal drawn at random over its whole raw range
// (saturated extremes included), Valid bits and whole frames dropped at
// random, NaN in every signal whose Valid bit is 0 (the estimator must not
// read it), time gaps up to 1 s. Outputs must stay finite; the worst step's
// cost is the cost figure that matters for the deadline.
class Hostile {
 public:
  std::uint32_t next_u32() {
    // xorshift32, fixed seed
    state_ ^= state_ << 13;
    state_ ^= state_ >> 17;
    state_ ^= state_ << 5;
    return state_;
  }
  /// Uniform in [-limit, limit]; one draw in eight is exactly +-limit.
  float value(float limit) {
    const std::uint32_t r = next_u32();
    if ((r & 7u) == 0u) {
      return (r & 8u) != 0u ? limit : -limit;
    }
    const float u = static_cast<float>(r >> 8) * (1.0f / 16777216.0f);
    return limit * (2.0f * u - 1.0f);
  }
  bool chance(std::uint32_t one_in) { return next_u32() % one_in == 0u; }

 private:
  std::uint32_t state_ = 0x1234567u;
};

std::uint32_t g_hostile_max_ticks = 0;

void test_estimator_hostile_inputs(Context& ctx) {
  const betamu::Params& p = kBuildParams;
  Hostile h;
  VehicleBus bus;
  CheckingFrameSink tx(0u);  // 1 s time jumps: the schedule restarts, not checked here
  g_task.init(p, nullptr);
  g_estimator.init(p);
  betamu::core::EstimatorInputs raw;
  betamu::core::EstimatorInputs in;
  betamu::core::EstimatorOutputs out;
  std::uint64_t t_us = 0;
  std::uint32_t non_finite = 0;
  std::uint32_t task_non_finite = 0;
  std::uint32_t bad_mu = 0;
  const float kNan = NAN;
  for (std::uint32_t k = 0; k < kSteps; ++k) {
    t_us += h.chance(50u) ? 1000000u : p.observer.period_ms * 1000u;
    raw = betamu::core::EstimatorInputs{};
    raw.time_us = t_us;
    // Raw limits of the matrix: int16 * scale.
    raw.yaw_rate_radps = h.value(3.2767f);
    raw.lat_accel_mps2 = h.value(32.767f);
    raw.long_accel_mps2 = h.value(32.767f);
    raw.road_wheel_angle_rad = h.value(32.767f) / p.vehicle.steering_ratio;
    raw.ground_speed_mps = h.value(327.67f);
    raw.yaw_rate_valid = !h.chance(8u);
    raw.lat_accel_valid = !h.chance(8u);
    raw.long_accel_valid = !h.chance(8u);
    raw.steering_valid = !h.chance(8u);
    raw.ground_speed_valid = !h.chance(8u);
    // Mostly a plausible common wheel speed, sometimes each wheel anywhere.
    const float common = h.value(327.67f);
    for (int w = 0; w < 4; ++w) {
      raw.wheel_speed_radps[w] = h.chance(4u) ? h.value(327.67f) : common;
      raw.wheel_speed_valid[w] = !h.chance(8u);
      raw.motor_current_a[w] = h.value(655.34f);
      raw.motor_current_valid[w] = !h.chance(8u);
    }
    bus.deliver(raw, p, h.chance(4u) ? (h.next_u32() & 0x7Fu) : 0u);
    g_task.tick(t_us, bus.rx(), tx, nullptr);
    if (!all_finite(g_task.last().outputs)) {
      ++task_non_finite;
    }
    in = g_task.last().inputs;
    // Whatever is not valid carries NaN: the estimator must not look at it.
    if (!in.yaw_rate_valid) in.yaw_rate_radps = kNan;
    if (!in.lat_accel_valid) in.lat_accel_mps2 = kNan;
    if (!in.long_accel_valid) in.long_accel_mps2 = kNan;
    if (!in.steering_valid) in.road_wheel_angle_rad = kNan;
    if (!in.ground_speed_valid) in.ground_speed_mps = kNan;
    for (int w = 0; w < 4; ++w) {
      if (!in.wheel_speed_valid[w]) in.wheel_speed_radps[w] = kNan;
      if (!in.motor_current_valid[w]) in.motor_current_a[w] = kNan;
    }
    const std::uint32_t t0 = CycleCounter::now();
    g_estimator.step(in, out);
    const std::uint32_t t1 = CycleCounter::now();
    const std::uint32_t ticks = CycleCounter::elapsed(t0, t1);
    g_hostile_max_ticks = ticks > g_hostile_max_ticks ? ticks : g_hostile_max_ticks;
    if (!all_finite(out)) {
      ++non_finite;
    }
    if (!(out.mu > 0.0f)) {
      ++bad_mu;
    }
  }
  ECU_CHECK(ctx, non_finite == 0u);
  ECU_CHECK(ctx, task_non_finite == 0u);
  ECU_CHECK(ctx, bad_mu == 0u);
  ECU_CHECK(ctx, task_rejected(g_task) == 0u);
  ECU_CHECK(ctx, tx.beta_mu_ == kSteps && tx.friction_detail_ == kSteps && tx.bad_ == 0u &&
                     tx.bad_counter_ == 0u && tx.bad_order_ == 0u && tx.bad_info_ == 0u &&
                     tx.info_ >= 1u);
}

// --- the control task, as the ECU runs it -------------------------------------

/// Microseconds from SysTick (25 MHz: 25 ticks per us), extended past the
/// 24-bit wrap; read at least twice per tick, far more often than it wraps.
class SysTickClock final : public betamu::task::ExecClock {
 public:
  std::uint64_t now_us() const override {
    const std::uint32_t t = CycleCounter::now();
    total_ticks_ += CycleCounter::elapsed(last_, t);
    last_ = t;
    return total_ticks_ / 25u;
  }

 private:
  mutable std::uint32_t last_ = CycleCounter::now();
  mutable std::uint64_t total_ticks_ = 0;
};

struct TaskCost {
  std::uint64_t ticks = 0;
  std::uint32_t max_ticks = 0;
  std::uint32_t n = 0;
};
TaskCost g_task_cost;

void test_control_task_drive(Context& ctx) {
  const betamu::Params& p = kBuildParams;
  betamu::ecu::SyntheticDrive drive(p, 8.0f, 0.06f, 4.0f);
  g_task.init(p, nullptr);
  VehicleBus bus;
  CheckingFrameSink tx(kInfoEveryTicks);
  SysTickClock clock;
  betamu::core::EstimatorInputs raw;
  std::uint32_t frames_sent = 0;
  std::uint32_t beta_valid_late = 0;
  std::uint32_t late_ticks = 0;
  float max_beta_error = 0.0f;
  for (std::uint32_t k = 0; k < kSteps; ++k) {
    drive.next(raw);
    frames_sent += bus.deliver(raw, p, 0u);
    const std::uint32_t t0 = CycleCounter::now();
    g_task.tick(raw.time_us, bus.rx(), tx, &clock);
    const std::uint32_t t1 = CycleCounter::now();
    const std::uint32_t ticks = CycleCounter::elapsed(t0, t1);
    g_task_cost.ticks += ticks;
    g_task_cost.max_ticks = ticks > g_task_cost.max_ticks ? ticks : g_task_cost.max_ticks;
    ++g_task_cost.n;
    if (raw.time_us > 3000000u) {
      ++late_ticks;
      if (tx.last_.status.flags.beta_valid) {
        ++beta_valid_late;
        const float e = std::fabs(tx.last_.body_slip_angle_rad - drive.truth().beta_rad);
        max_beta_error = e > max_beta_error ? e : max_beta_error;
      }
    }
  }
  const betamu::task::TaskStatistics& st = g_task.stats();
  ECU_CHECK(ctx, st.cycles == kSteps);
  ECU_CHECK(ctx, st.overruns == 0u);
  std::uint32_t accepted = 0;
  std::uint32_t rejected = 0;
  for (std::uint32_t i = 0; i < proto::kRxMsgCount; ++i) {
    accepted += st.accepted[i];
    rejected += st.rejected[i];
  }
  ECU_CHECK(ctx, accepted == frames_sent);
  ECU_CHECK(ctx, rejected == 0u && st.unknown_frames == 0u);
  ECU_CHECK(ctx, tx.beta_mu_ == kSteps && tx.observer_state_ == kSteps &&
                     tx.friction_detail_ == kSteps && tx.other_ == 0u);
  // Three frames every tick, and BETAMU_INFO once a second.
  ECU_CHECK(ctx, tx.info_ == info_frames_in(kSteps) && tx.bad_info_ == 0u);
  ECU_CHECK(ctx, tx.sent_ == betamu::task::kTxFramesPerTick * kSteps + info_frames_in(kSteps));
  ECU_CHECK(ctx, tx.bad_ == 0u && tx.bad_counter_ == 0u && tx.bad_order_ == 0u);
  ECU_CHECK(ctx, st.tx_failures == 0u);
  Line().str("RESULT control task: ").u64(st.cycles).str(" ticks, ").u64(accepted)
      .str(" frames accepted, ").u64(tx.sent_).str(" sent (").u64(tx.info_)
      .str(" BETAMU_INFO, ConfigHash ").hex(g_task.info().config_hash24, 6)
      .str("); BetaValid in ").u64(beta_valid_late)
      .str(" of ").u64(late_ticks).str(" ticks after 3 s, max |beta - beta_true| ")
      .fixed(max_beta_error, 5).str(" rad (as published, 0.0001 rad resolution)").flush();
}

const betamu::ecu::TestCase kTests[] = {
    {"build_params_in_schema", test_build_params_in_schema},
    {"build_params_default_vehicle", test_build_params_default_vehicle},
    {"crc_check_value", test_crc_check_value},
    {"codec_round_trip", test_codec_round_trip},
    {"rx_checks", test_rx_checks},
    {"estimator_drive", test_estimator_drive},
    {"estimator_hostile_inputs", test_estimator_hostile_inputs},
    {"control_task_drive", test_control_task_drive},
    {"bxcan_timing", betamu::ecu::test_bxcan_timing},
    {"spsc_ring", betamu::ecu::test_spsc_ring},
    {"candump_line", betamu::ecu::test_candump_line},
};

void print_cost(std::uint32_t milli_insns_per_tick) {
  const std::uint64_t n = g_cost.steps == 0u ? 1u : g_cost.steps;
  const auto insns = [milli_insns_per_tick](std::uint64_t ticks) {
    return (ticks * milli_insns_per_tick + 500u) / 1000u;
  };
  Line().str("COST calibration: ").u64(milli_insns_per_tick).str(" milli-instructions per SysTick tick")
      .flush();
  Line().str("COST estimator step: mean ").u64(insns(g_cost.estimator_ticks) / n)
      .str(" insns, max ").u64(insns(g_cost.estimator_max_ticks)).str(" insns (")
      .u64(g_cost.estimator_ticks / n).str(" / ").u64(g_cost.estimator_max_ticks)
      .str(" SysTick ticks)").flush();
  const std::uint64_t nt = g_task_cost.n == 0u ? 1u : g_task_cost.n;
  Line().str("COST control task tick (betamu::task::ControlTask::tick, what the ECU runs): mean ")
      .u64(insns(g_task_cost.ticks) / nt).str(" insns, max ").u64(insns(g_task_cost.max_ticks))
      .str(" insns").flush();
  Line().str("COST estimator step, hostile inputs: max ").u64(insns(g_hostile_max_ticks))
      .str(" insns").flush();
  Line().str("STACK peak ").u64(betamu::ecu::stack_peak_bytes()).str(" of ")
      .u64(betamu::ecu::stack_size_bytes()).str(" bytes").flush();
}

}  // namespace

int main() {
  CycleCounter::start();
  const std::uint32_t milli_insns_per_tick = CycleCounter::calibrate_milli_insns_per_tick();
  Line().str("betamu ECU self-test: vehicle ").str(kBuildParams.name).str(", ").u64(kSteps)
      .str(" steps of ").u64(kBuildParams.observer.period_ms).str(" ms").flush();
  const bool ok = betamu::ecu::run_tests(kTests, sizeof(kTests) / sizeof(kTests[0]));
  print_cost(milli_insns_per_tick);
  // The stack must keep a margin: less than half of the reserved stack used.
  const bool stack_ok = betamu::ecu::stack_peak_bytes() < betamu::ecu::stack_size_bytes() / 2u;
  if (!stack_ok) {
    Line().str("FAILED: stack use above half of the reserved stack").flush();
  }
  return ok && stack_ok && milli_insns_per_tick != 0u ? 0 : 1;
}
