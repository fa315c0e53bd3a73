// Fuzz target: the whole control task (firmware/task, ControlTask::tick) on a
// fuzzed stream of timed frames and tick times, then clean input. Input:
//   byte 0: bit 0 vehicle with GROUND_SPEED, bit 1 no motor currents
//   then records:
//   - a frame (op bit 7 clear): op bits 0..2 the identifier (the 7 input
//     frames, or one outside the matrix), bit 3 write the right CRC, bit 4
//     write the next alive counter of that id, bit 5 a DLC other than 8
//     (from the next byte), bit 6 an extended/remote frame; then 8 data
//     bytes and a u16 receive time before the next tick, us;
//   - a tick (op bit 7 set): bits 0..5 and a u16 the step to the next tick
//     time, us (at least 1: tick times strictly increase, as tick() requires),
//     bit 6: a jump of up to 2^32 us instead.
// Invariants, every tick:
// - no crash, no undefined behaviour, no leak;
// - exactly one BETA_MU and one OBSERVER_STATE frame, each classic 11-bit,
//   DLC 8, the right CRC (a bitwise CRC-8/SAE-J1850 here) and an alive
//   counter one more (mod 16) than that id's previous frame;
// - the frames carry the report's signals, and every published value is
//   finite and in range: |BodySlipAngle| <= 0.7 rad, RoadFriction in
//   [0.05, 2], |VehicleSpeed| <= 150 m/s, |YawRateEstimate| <= 3 rad/s, slip
//   angles |.| <= 1.6 rad, FaultCode <= 15; every estimator output finite;
// - BetaValid = 1 only with usable yaw rate, lateral acceleration and
//   steering samples (accepted <= 100 ms ago, Valid bit 1), a usable speed
//   source, and FaultCode not 1, 2 or 3;
// - statistics: cycles equal the ticks run.
// Recovery: then every input frame every 10 ms (straight driving at 20 m/s,
// free-rolling wheels); BetaValid must be back within the bound of
// recovery_bound.hpp (what holds on the code today: T_lock of the speed
// estimator plus the plausibility checks' return, seconds), counted from the speed after 3
// clean ticks (the first ones still see the prefix's last frames); beyond the
// kCleanTicks horizon the speed must approach the wheels' at least at that rate.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/task/control_task.hpp"
#include "fuzz_support.hpp"
#include "recovery_bound.hpp"

namespace protocol = betamu::protocol;
namespace task = betamu::task;
using betamu::hal::CanFrame;
using betamu::hal::TimedCanFrame;
using protocol::RxMsg;

namespace {

constexpr std::size_t kMaxTicks = 600;       ///< fuzzed ticks at most
constexpr std::size_t kMaxFrames = 4000;     ///< fuzzed frames at most
constexpr int kCleanTicks = 2000;            ///< clean ticks after the prefix at most (20 s at 10 ms)

const std::uint32_t kIds[8] = {protocol::kIdImu,
                               protocol::kIdSteering,
                               protocol::kIdWheelSpeedFront,
                               protocol::kIdWheelSpeedRear,
                               protocol::kIdMotorCurrentFront,
                               protocol::kIdMotorCurrentRear,
                               protocol::kIdGroundSpeed,
                               0x1FFu};  // outside the matrix

class Source final : public task::FrameSource {
 public:
  std::vector<TimedCanFrame> pending;
  std::size_t next_index = 0;
  std::uint64_t limit_us = 0;
  bool next(TimedCanFrame& out) override {
    if (next_index >= pending.size() || pending[next_index].time_us > limit_us) return false;
    out = pending[next_index++];
    return true;
  }
  void compact() {
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(next_index));
    next_index = 0;
  }
};

class Sink final : public task::FrameSink {
 public:
  std::vector<CanFrame> sent;
  bool send(const CanFrame& f) override {
    sent.push_back(f);
    return true;
  }
};

std::uint8_t ref_crc(const CanFrame& f) {
  std::uint8_t bytes[9] = {static_cast<std::uint8_t>(f.id & 0xFFu),
                           static_cast<std::uint8_t>((f.id >> 8) & 0xFFu)};
  for (int i = 0; i < 7; ++i) bytes[2 + i] = f.data[i];
  std::uint8_t crc = 0xFF;
  for (std::uint8_t b : bytes) {
    crc ^= b;
    for (int k = 0; k < 8; ++k) {
      crc = static_cast<std::uint8_t>((crc & 0x80u) ? ((crc << 1) ^ 0x1Du) : (crc << 1));
    }
  }
  return static_cast<std::uint8_t>(crc ^ 0xFFu);
}

struct Checker {
  std::uint64_t ticks = 0;
  bool have_counter[2] = {false, false};
  std::uint8_t counter[2] = {0, 0};

  void after_tick(const task::ControlTask& t, const Sink& sink, std::size_t first_new) {
    ++ticks;
    const task::TickReport& r = t.last();
    int n_bm = 0, n_os = 0;
    for (std::size_t i = first_new; i < sink.sent.size(); ++i) {
      const CanFrame& f = sink.sent[i];
      FUZZ_CHECK(!f.extended && !f.remote && !f.fd && f.len == 8, "published frame 0x%X shape", f.id);
      FUZZ_CHECK(f.data[7] == ref_crc(f), "published frame 0x%X: CRC 0x%02X, expected 0x%02X", f.id,
                 f.data[7], ref_crc(f));
      int k = -1;
      if (f.id == protocol::kIdBetaMu) {
        k = 0;
        ++n_bm;
        protocol::BetaMuSignals s;
        FUZZ_CHECK(protocol::unpack_beta_mu(f, s), "unpack BETA_MU");
        FUZZ_CHECK(std::fabs(s.body_slip_angle_rad) <= 0.7f + protocol::kScaleSlipAngle, "BodySlipAngle %g",
                   static_cast<double>(s.body_slip_angle_rad));
        FUZZ_CHECK(s.road_friction >= 0.05f - protocol::kScaleFriction &&
                       s.road_friction <= 2.0f + protocol::kScaleFriction,
                   "RoadFriction %g", static_cast<double>(s.road_friction));
        FUZZ_CHECK(std::fabs(s.vehicle_speed_mps) <= 150.0f + protocol::kScaleVehicleSpeed, "VehicleSpeed %g",
                   static_cast<double>(s.vehicle_speed_mps));
        FUZZ_CHECK(s.status.flags.beta_valid == r.beta_mu.status.flags.beta_valid &&
                       s.status.flags.mu_identified == r.beta_mu.status.flags.mu_identified &&
                       s.status.flags.degraded == r.beta_mu.status.flags.degraded &&
                       s.status.flags.tire_saturation == r.beta_mu.status.flags.tire_saturation,
                   "BETA_MU bits differ from the report");
        FUZZ_CHECK(std::fabs(s.body_slip_angle_rad - r.beta_mu.body_slip_angle_rad) <= protocol::kScaleSlipAngle &&
                       std::fabs(s.road_friction - r.beta_mu.road_friction) <= protocol::kScaleFriction &&
                       std::fabs(s.vehicle_speed_mps - r.beta_mu.vehicle_speed_mps) <= protocol::kScaleVehicleSpeed,
                   "BETA_MU values differ from the report");
        if (s.status.flags.beta_valid) check_beta_valid(t);
      } else if (f.id == protocol::kIdObserverState) {
        k = 1;
        ++n_os;
        protocol::ObserverStateSignals s;
        FUZZ_CHECK(protocol::unpack_observer_state(f, s), "unpack OBSERVER_STATE");
        FUZZ_CHECK(std::fabs(s.yaw_rate_estimate_radps) <= 3.0f + protocol::kScaleYawRate, "YawRateEstimate %g",
                   static_cast<double>(s.yaw_rate_estimate_radps));
        FUZZ_CHECK(std::fabs(s.front_slip_angle_rad) <= 1.6f + protocol::kScaleSlipAngle &&
                       std::fabs(s.rear_slip_angle_rad) <= 1.6f + protocol::kScaleSlipAngle,
                   "slip angles %g %g", static_cast<double>(s.front_slip_angle_rad),
                   static_cast<double>(s.rear_slip_angle_rad));
        FUZZ_CHECK(s.fault_code == r.observer_state.fault_code && s.fault_code <= 15u, "FaultCode %u",
                   s.fault_code);
        if (r.beta_mu.status.flags.beta_valid) {
          FUZZ_CHECK(s.fault_code != 1u && s.fault_code != 2u && s.fault_code != 3u,
                     "BetaValid with FaultCode %u", s.fault_code);
        }
      }
      if (k >= 0) {
        const std::uint8_t c = protocol::frame_counter(f);
        if (have_counter[k]) {
          FUZZ_CHECK(c == protocol::next_counter(counter[k]), "frame 0x%X counter %u after %u", f.id, c,
                     counter[k]);
        }
        have_counter[k] = true;
        counter[k] = c;
      }
    }
    FUZZ_CHECK(n_bm == 1 && n_os == 1, "tick %llu: %d BETA_MU and %d OBSERVER_STATE frames",
               static_cast<unsigned long long>(ticks), n_bm, n_os);
    const betamu::core::EstimatorOutputs& o = r.outputs;
    const float all[] = {o.beta_rad, o.yaw_rate_est_radps, o.alpha_front_rad, o.alpha_rear_rad, o.mu,
                         o.mu_model, o.mu_uncertainty, o.mu_confidence, o.speed_mps, o.yaw_moment_nm,
                         o.fx_n[0], o.fx_n[1], o.fx_n[2], o.fx_n[3], o.fz_n[0], o.fz_n[1], o.fz_n[2],
                         o.fz_n[3], o.beta_kinematic_rad, o.mu_longitudinal, o.mu_lower_bound,
                         o.mu_lateral, o.cornering_scale, r.beta_linear_rad};
    for (float x : all) FUZZ_CHECK(std::isfinite(x), "a tick output is %g", static_cast<double>(x));
    FUZZ_CHECK(t.stats().cycles == ticks, "cycles %llu after %llu ticks",
               static_cast<unsigned long long>(t.stats().cycles), static_cast<unsigned long long>(ticks));
  }

  static void check_beta_valid(const task::ControlTask& t) {
    FUZZ_CHECK(t.yaw_rate().usable && t.lat_accel().usable, "BetaValid without a usable IMU sample");
    FUZZ_CHECK(t.steering_wheel_angle().usable, "BetaValid without a usable steering sample");
    bool speed = t.ground_speed().usable && t.params().inputs.ground_speed;
    for (int i = 0; i < 4; ++i) speed = speed || (t.wheel_speed(i).usable && t.params().inputs.wheel_speeds);
    FUZZ_CHECK(speed, "BetaValid without a usable speed source");
  }
};

/// Every input frame of straight driving at 20 m/s, with the next counter of each id.
void clean_frames(std::uint64_t rx_us, const betamu::Params& p, std::uint8_t (&cnt)[8], Source& src) {
  const float kSpeed_mps = fuzz::kCleanSpeed_mps;
  const float w = kSpeed_mps / p.wheel.radius_m;
  TimedCanFrame f;
  f.time_us = rx_us;
  auto next = [&cnt](int i) { return cnt[i] = protocol::next_counter(cnt[i]); };
  protocol::pack_imu(protocol::ImuSignals{0.0f, 0.0f, 0.0f, true, true, true}, next(0), f.frame);
  src.pending.push_back(f);
  protocol::pack_steering(protocol::SteeringSignals{0.0f, 0.0f, true}, next(1), f.frame);
  src.pending.push_back(f);
  protocol::pack_wheel_speed(protocol::kIdWheelSpeedFront, {w, w, true, true}, next(2), f.frame);
  src.pending.push_back(f);
  protocol::pack_wheel_speed(protocol::kIdWheelSpeedRear, {w, w, true, true}, next(3), f.frame);
  src.pending.push_back(f);
  protocol::pack_motor_current(protocol::kIdMotorCurrentFront, {0.0f, 0.0f, true, true}, next(4), f.frame);
  src.pending.push_back(f);
  protocol::pack_motor_current(protocol::kIdMotorCurrentRear, {0.0f, 0.0f, true, true}, next(5), f.frame);
  src.pending.push_back(f);
  protocol::pack_ground_speed(protocol::GroundSpeedSignals{kSpeed_mps, true}, next(6), f.frame);
  src.pending.push_back(f);
}

bool g_report = false;  ///< FUZZ_TASK_REPORT set: print the recovery time, assert nothing about it
constexpr int kReportTicks = 60000;  ///< the horizon then (600 s)

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_report = std::getenv("FUZZ_TASK_REPORT") != nullptr;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Bytes b(data, size);
  betamu::Params p = betamu::default_params();
  const std::uint8_t mode = b.u8();
  if (mode & 1u) p.inputs.ground_speed = true;
  if (mode & 2u) p.inputs.motor_currents = false;
  static task::ControlTask t;  // large: not on the stack
  t.init(p);
  Source src;
  Sink sink;
  Checker check;
  std::uint8_t cnt[8] = {};
  std::uint64_t tick_us = 10000;
  std::size_t frames = 0;
  while (b.left() > 0 && check.ticks < kMaxTicks && frames < kMaxFrames) {
    const std::uint8_t op = b.u8();
    if ((op & 0x80u) == 0u) {
      TimedCanFrame f;
      const unsigned sel = op & 7u;
      f.frame.id = kIds[sel];
      f.frame.len = 8;
      if (op & 0x20u) f.frame.len = static_cast<std::uint8_t>(b.u8() % 65u);
      if (op & 0x40u) {
        f.frame.extended = (op & 1u) != 0u;
        f.frame.remote = (op & 1u) == 0u;
      }
      b.fill(f.frame.data, 8);
      if (op & 0x10u) {
        cnt[sel] = protocol::next_counter(cnt[sel]);
        f.frame.data[6] = static_cast<std::uint8_t>((f.frame.data[6] & 0xF0u) | cnt[sel]);
      }
      if (op & 0x08u) f.frame.data[7] = protocol::frame_crc(f.frame.id, f.frame.data);
      const std::uint16_t before = b.u16();
      f.time_us = tick_us > before ? tick_us - before : 0u;
      src.pending.push_back(f);
      ++frames;
    } else {
      const std::size_t first_new = sink.sent.size();
      src.limit_us = tick_us;
      t.tick(tick_us, src, sink, nullptr);
      src.compact();
      check.after_tick(t, sink, first_new);
      std::uint64_t step = (op & 0x40u) ? static_cast<std::uint64_t>(b.u32())
                                        : ((static_cast<std::uint64_t>(op & 0x3Fu) << 16) | b.u16());
      if (step == 0u) step = 1u;
      tick_us += step;
      // Frames still pending that were received before the next tick stay.
    }
  }
  // Clean input: every frame 8 ms before each tick, ticks every 10 ms.
  src.pending.clear();
  src.next_index = 0;
  // The first clean ticks still see the prefix's last frames (a clean frame
  // whose counter repeats a fuzzed one is rejected once) and interpolate
  // between them and the clean ones: the bound counts from the speed after
  // kSettleTicks clean ticks.
  constexpr int kSettleTicks = 3;
  float v0 = fuzz::kCleanSpeed_mps;
  int bound = 0;
  int regained = -1;
  int horizon = kSettleTicks;
  for (int k = 0; k < horizon; ++k) {
    tick_us += 10000u;
    clean_frames(tick_us - 8000u, p, cnt, src);
    const std::size_t first_new = sink.sent.size();
    src.limit_us = tick_us;
    t.tick(tick_us, src, sink, nullptr);
    src.compact();
    check.after_tick(t, sink, first_new);
    if (sink.sent.size() > 4096u) sink.sent.clear();
    if (k + 1 == kSettleTicks) {
      const betamu::core::EstimatorOutputs& o = t.last().outputs;
      v0 = o.status.flags.speed_valid ? o.speed_mps : fuzz::kCleanSpeed_mps;
      bound = kSettleTicks + fuzz::recovery_bound_periods(v0, p);
      horizon = g_report ? kReportTicks : (bound < kCleanTicks ? bound : kCleanTicks);
    }
    if (g_report && std::getenv("FUZZ_TASK_TRACE") != nullptr && (k < 5 || k % 100 == 0)) {
      const task::TickReport& r = t.last();
      std::printf("clean %d: code %u degraded %d BetaValid(estimator) %d speed %.2f\n", k,
                  r.observer_state.fault_code, r.beta_mu.status.flags.degraded,
                  r.outputs.status.flags.beta_valid, static_cast<double>(r.outputs.speed_mps));
    }
    if (t.last().beta_mu.status.flags.beta_valid && regained < 0) regained = k + 1;
    if (regained > 0 && k + 1 >= kSettleTicks) break;
  }
  if (g_report) {
    std::printf("task-recovery mode %u ticks %llu frames %zu v0 %.2f bound %d regained %d\n", mode & 3u,
                static_cast<unsigned long long>(check.ticks), frames, static_cast<double>(v0), bound,
                regained);
    return 0;
  }
  if (bound <= kCleanTicks) {
    FUZZ_CHECK(regained >= 1, "BetaValid not back within %d clean ticks (v0 %g m/s)", bound,
               static_cast<double>(v0));
  } else if (regained < 0) {
    const float dt_s = 0.001f * static_cast<float>(p.observer.period_ms);
    const float left = (fuzz::kCleanSpeed_mps - v0) *
                       std::exp(-static_cast<float>(kCleanTicks - kSettleTicks) * dt_s / p.observer.speed_slip_tau_s);
    const float tol = 0.3f + 0.03f * fuzz::kCleanSpeed_mps;  // the speed estimator's tolerance
    const float v = t.last().outputs.speed_mps;
    FUZZ_CHECK(std::fabs(fuzz::kCleanSpeed_mps - v) <= std::fabs(left) + tol + 0.1f,
               "speed %g m/s after %d clean ticks from v0 %g m/s: slower than speed_slip_tau",
               static_cast<double>(v), kCleanTicks, static_cast<double>(v0));
  }
  return 0;
}
