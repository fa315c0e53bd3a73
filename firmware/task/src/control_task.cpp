#include "betamu/task/control_task.hpp"

#include <cmath>

#include "betamu/params_hash.hpp"
#include "betamu/protocol/frame_table.hpp"
#include "betamu/task/sw_version.hpp"

namespace betamu::task {

using protocol::RxMsg;
using protocol::RxSignal;
using protocol::RxVerdict;

namespace {

constexpr std::uint32_t idx(RxMsg m) { return static_cast<std::uint32_t>(m); }

/// The every-tick output rows of the frame table, in the order publish() packs them.
constexpr bool tx_rows_in_publish_order() {
  const std::uint32_t order[] = {protocol::kIdBetaMu, protocol::kIdObserverState,
                                 protocol::kIdFrictionDetail};
  std::uint32_t n = 0;
  for (const protocol::TxFrameRow& r : protocol::kTxFrames) {
    if (!r.every_tick) continue;
    if (n >= 3u || r.id != order[n]) return false;
    ++n;
  }
  return n == 3u;
}
static_assert(tx_rows_in_publish_order(), "publish() packs the every-tick rows in table order");
static_assert(protocol::tx_row(protocol::kIdBetamuInfo).id == protocol::kIdBetamuInfo &&
                  !protocol::tx_row(protocol::kIdBetamuInfo).every_tick,
              "BETAMU_INFO is an output row of its own period");

/// BETAMU_INFO's ConfigHash: the low 24 bits of the configuration hash.
constexpr std::uint32_t kConfigHash24Mask = 0x00FFFFFFu;

/// The input rows' signal slots lie inside the sample store.
constexpr bool rx_rows_fit_slots() {
  for (const protocol::RxFrameRow& r : protocol::kRxFrames) {
    if (r.signal_count > protocol::kMaxSignalsPerFrame ||
        static_cast<std::uint32_t>(r.first_signal) + r.signal_count > protocol::kRxSignalCount) {
      return false;
    }
  }
  return true;
}
static_assert(rx_rows_fit_slots(), "every row's signals are sample slots");

bool finite(float x) { return std::isfinite(x); }

void clear_sample(Sample& s) { s = Sample{}; }

/// A newly accepted sample: the last one becomes the previous one (kept for
/// interpolation only while its Valid bit was 1).
void set_sample(Sample& s, float value, bool valid_bit, std::uint64_t rx_us) {
  s.have_prev = s.valid_bit && s.rx_us != 0u;
  s.prev_value = s.value;
  s.prev_rx_us = s.rx_us;
  s.value = value;
  s.valid_bit = valid_bit;
  s.rx_us = rx_us;
}

/// The sample's value at tick - delay_us, interpolated between the last
/// two samples (never extrapolated: held at either end); instant_us is the
/// instant the value describes (tick - delay_us when interpolated, else the
/// held sample's receive time).
float aligned_value(const Sample& s, std::uint64_t tick_us, std::uint64_t delay_us,
                    std::uint64_t& instant_us) {
  instant_us = s.rx_us;
  if (!s.have_prev || s.rx_us <= s.prev_rx_us || s.rx_us - s.prev_rx_us > kAlignMaxGapUs ||
      !finite(s.prev_value) || !finite(s.value)) {
    return s.value;
  }
  const std::uint64_t t_ref = tick_us > delay_us ? tick_us - delay_us : 0u;
  if (t_ref >= s.rx_us) {
    return s.value;
  }
  if (t_ref <= s.prev_rx_us) {
    instant_us = s.prev_rx_us;
    return s.prev_value;
  }
  instant_us = t_ref;
  // Both spans are below kAlignMaxGapUs (checked above), so they convert
  // through 32 bits: the same float (the same integer, rounded once), but one
  // vcvt on the Cortex-M4F instead of libgcc's 64-bit __floatundisf.
  const auto span = [](std::uint64_t d_us) { return static_cast<float>(static_cast<std::uint32_t>(d_us)); };
  const float w = span(t_ref - s.prev_rx_us) / span(s.rx_us - s.prev_rx_us);
  return s.prev_value + w * (s.value - s.prev_value);
}

}  // namespace

protocol::FrictionDetailSignals friction_detail_signals(const core::EstimatorOutputs& o,
                                                        bool mu_identified) {
  protocol::FrictionDetailSignals fd;
  fd.mu_lower_bound = o.mu_lower_bound;
  fd.mu_uncertainty = o.mu_uncertainty;
  fd.cornering_scale = o.cornering_scale;
  // The estimator's FRICTION_DETAIL bits as they are (core/status.hpp);
  // MuHeld only under the published MuIdentified.
  fd.status.value = core::frame_status_bits(o.status.value, core::kFrictionDetailShift);
  fd.status.flags.mu_held = fd.status.flags.mu_held && mu_identified;
  return fd;
}

bool ControlTask::expected(RxMsg msg) const {
  const std::uint32_t i = idx(msg);
  return i < protocol::kRxMsgCount && protocol::rx_expected(protocol::kRxFrames[i], params().inputs);
}

void ControlTask::clear_receive_state() {
  rx_.reset();
  for (Sample& s : samples_) clear_sample(s);
  for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
    frame_rx_us_[i] = 0;
    frame_seen_[i] = false;
  }
  last_rx_time_us_ = 0;
}

void ControlTask::init(const Params& p, core::Estimator* shadow_linear, std::uint64_t hash) {
  config_hash_ = hash;
  info_ = protocol::BetamuInfoSignals{};
  info_.version_major = kSwVersionMajor;
  info_.version_minor = kSwVersionMinor;
  info_.version_patch = kSwVersionPatch;
  info_.config_hash24 = static_cast<std::uint32_t>(config_hash_) & kConfigHash24Mask;
  counter_info_ = 0;
  info_started_ = false;
  next_info_us_ = 0;
  estimator_.init(p);
  linear_ = shadow_linear;
  if (linear_ != nullptr) {
    Params lp = p;
    lp.observer.model = ObserverModel::Linear;
    linear_->init(lp);
  }
  clear_receive_state();
  counter_beta_mu_ = 0;
  counter_observer_state_ = 0;
  counter_friction_detail_ = 0;
  have_overrun_ = false;
  last_overrun_us_ = 0;
  have_tx_failure_ = false;
  last_tx_failure_us_ = 0;
  bus_off_events_seen_ = 0;
  last_tick_us_ = 0;
  beta_inputs_missing_ = true;
  beta_inputs_missing_since_us_ = 0;
  started_ = false;
  align_delay_us_ = kAlignDelayMaxUs;
  align_window_started_ = false;
  align_window_start_us_ = 0;
  report_ = TickReport{};
  stats_ = TaskStatistics{};
}

void ControlTask::restart_after_time_jump(std::uint64_t t) {
  // The tick time went backwards: every receive time, age and hold of the
  // receive state refers to a time base that cannot be trusted any more. It
  // restarts as after an outage (every input missing until its frames come
  // again), and so does the estimator, whose own times (mu hold, events)
  // refer to the old base too.
  clear_receive_state();
  have_overrun_ = have_overrun_ && last_overrun_us_ <= t;
  have_tx_failure_ = have_tx_failure_ && last_tx_failure_us_ <= t;
  next_info_us_ = t;  // the identity frame's schedule restarts too: due at once
  estimator_.reset();
  if (linear_ != nullptr) linear_->reset();
  ++stats_.estimator_resets;
  ++stats_.time_jumps_back;
  beta_inputs_missing_ = true;
  beta_inputs_missing_since_us_ = t;
}

void ControlTask::note_missed_deadlines(std::uint32_t missed, std::uint64_t now_us) {
  if (missed == 0u) {
    return;
  }
  stats_.overruns += missed;
  have_overrun_ = true;
  last_overrun_us_ = now_us;
}

void ControlTask::note_outage(std::uint64_t since_us) {
  if (!started_) {
    return;
  }
  if (!beta_inputs_missing_ || since_us < beta_inputs_missing_since_us_) {
    beta_inputs_missing_since_us_ = since_us;
  }
  beta_inputs_missing_ = true;
}

void ControlTask::accept(const hal::CanFrame& frame, RxMsg msg, std::uint64_t rx_time_us) {
  const std::uint32_t i = idx(msg);
  if (i >= protocol::kRxMsgCount) return;
  const protocol::RxFrameRow& row = protocol::kRxFrames[i];
  protocol::RxSignals s;
  if (row.unpack == nullptr || !row.unpack(frame, s)) return;
  const std::uint32_t first = static_cast<std::uint32_t>(row.first_signal);
  for (std::uint32_t k = 0; k < row.signal_count; ++k) {
    set_sample(samples_[first + k], s.value[k], s.valid[k], rx_time_us);
  }
  frame_rx_us_[i] = rx_time_us;
  frame_seen_[i] = true;
}

void ControlTask::drain(std::uint64_t tick_time_us, FrameSource& rx) {
  std::uint32_t n = 0;
  // One frame object for the whole drain: next() writes a whole frame, and
  // constructing one per frame zeroed its 80 bytes every time (a memset of
  // about 70 instructions a frame on the ECU, tools/ecu-profile).
  hal::TimedCanFrame f;
  for (; n < kMaxFramesPerTick; ++n) {
    if (!rx.next(f)) {
      break;
    }
    const hal::CanFrame& fr = f.frame;
    const RxMsg msg =
        (fr.extended || fr.remote || fr.fd) ? RxMsg::Count : protocol::rx_msg_of(fr.id);
    if (msg == RxMsg::Count) {
      ++stats_.unknown_frames;
      continue;
    }
    if (!expected(msg)) {
      ++stats_.ignored[idx(msg)];  // an input the vehicle does not have: no error
      continue;
    }
    // Untrusted timestamps: a frame cannot be received after this tick nor
    // before the previous frame handed to the checks.
    std::uint64_t t = f.time_us;
    if (t > tick_time_us) t = tick_time_us;
    if (t < last_rx_time_us_) t = last_rx_time_us_;
    last_rx_time_us_ = t;
    const RxVerdict v = rx_.check(fr, t);
    if (v == RxVerdict::Accepted) {
      ++stats_.accepted[idx(msg)];
      accept(fr, msg, t);
    } else if (v == RxVerdict::UnknownId) {
      ++stats_.unknown_frames;
    } else {
      ++stats_.rejected[idx(msg)];
    }
  }
  if (n == kMaxFramesPerTick) {
    ++stats_.drain_limit_hits;
  }
}

void ControlTask::refresh_samples(std::uint64_t tick_time_us) {
  // What a frame's signals share (its age, whether it is expected, seen and
  // not missing) once per frame, then each signal's Valid bit and value.
  report_.align_delay_us = align_delay_us_;
  for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
    const RxMsg msg = static_cast<RxMsg>(i);
    const std::uint64_t age =
        (frame_seen_[i] && tick_time_us >= frame_rx_us_[i]) ? tick_time_us - frame_rx_us_[i] : 0u;
    const bool frame_usable = expected(msg) && frame_seen_[i] && !rx_.missing(msg, tick_time_us);
    report_.frame_seen[i] = frame_seen_[i];
    report_.frame_age_us[i] = age;
    const protocol::RxFrameRow& row = protocol::kRxFrames[i];
    const std::uint32_t first = static_cast<std::uint32_t>(row.first_signal);
    for (std::uint32_t k = 0; k < row.signal_count; ++k) {
      Sample& s = samples_[first + k];
      s.age_us = age;
      s.usable = frame_usable && s.valid_bit;
      s.aligned = aligned_value(s, tick_time_us, align_delay_us_, s.instant_us);
    }
  }
}

void ControlTask::measure_phases(std::uint64_t t) {
  if (stats_.align_chosen) {
    return;
  }
  if (align_window_started_ && t < align_window_start_us_) {
    align_window_started_ = false;  // the tick time went back: the window starts again
  }
  bool all_fresh = true;
  for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
    const RxMsg m = static_cast<RxMsg>(i);
    if (expected(m) && (!frame_seen_[i] || frame_rx_us_[i] > t || rx_.stale(m, t))) {
      all_fresh = false;
    }
  }
  if (!align_window_started_) {
    if (!all_fresh) {
      return;
    }
    align_window_started_ = true;
    align_window_start_us_ = t;
    for (std::uint64_t& a : stats_.align_phase_max_us) a = 0;
  }
  if (all_fresh) {
    for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
      if (!expected(static_cast<RxMsg>(i))) continue;
      const std::uint64_t age = t - frame_rx_us_[i];
      if (age <= kAlignPhaseMaxUs && age > stats_.align_phase_max_us[i]) {
        stats_.align_phase_max_us[i] = age;
      }
    }
  }
  if (t - align_window_start_us_ < kAlignWindowUs) {
    return;
  }
  // The smallest D that covers every expected sender's latest measured phase
  // plus the margin, at most one sender period.
  std::uint64_t latest = 0;
  for (std::uint64_t a : stats_.align_phase_max_us) {
    if (a > latest) latest = a;
  }
  const std::uint64_t d = latest + kAlignMarginUs;
  stats_.align_delay_chosen_us = d < kAlignDelayMaxUs ? d : kAlignDelayMaxUs;
  if (kAlignUseMeasuredDelay) align_delay_us_ = stats_.align_delay_chosen_us;
  stats_.align_delay_us = align_delay_us_;
  stats_.align_chosen = true;
  stats_.align_chosen_at_us = t;
}

void ControlTask::build_conditions(std::uint64_t t) {
  StatusConditions& c = report_.conditions;
  c = StatusConditions{};
  c.imu_stale = rx_.stale(RxMsg::Imu, t);
  c.imu_missing = !yaw_rate().usable || !lat_accel().usable;
  c.long_accel_missing = !long_accel().usable;
  c.steering_stale = rx_.stale(RxMsg::Steering, t);
  c.steering_missing = !steering_wheel_angle().usable;
  if (params().inputs.wheel_speeds) {
    c.wheel_speed_stale =
        rx_.stale(RxMsg::WheelSpeedFront, t) || rx_.stale(RxMsg::WheelSpeedRear, t);
    for (int i = 0; i < 4; ++i) {
      if (wheel_speed(i).usable) {
        c.any_wheel_speed = true;
      } else {
        c.wheel_speed_missing = true;
      }
    }
  }
  // Per axle (inputs.motor_currents_front / _rear, default inputs.motor_currents).
  for (int axle = 0; axle < 2; ++axle) {
    if (!motor_currents_sent(params().inputs, axle)) continue;
    c.motor_current_stale = c.motor_current_stale ||
                            rx_.stale(axle == 0 ? RxMsg::MotorCurrentFront : RxMsg::MotorCurrentRear, t);
    for (int i = 2 * axle; i < 2 * axle + 2; ++i) {
      if (!motor_current(i).usable) {
        c.motor_current_missing = true;
      }
    }
  }
  c.ground_speed_expected = params().inputs.ground_speed;
  if (c.ground_speed_expected) {
    c.ground_speed_stale = rx_.stale(RxMsg::GroundSpeed, t);
    c.ground_speed_missing = !ground_speed().usable;
  }
  for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
    const RxMsg m = static_cast<RxMsg>(i);
    if (expected(m) && rx_.rejected_recently(m, t)) {
      c.frame_rejected = true;
    }
  }
  c.overrun = have_overrun_ && t >= last_overrun_us_ && (t - last_overrun_us_) < kConditionHoldUs;
}

void ControlTask::note_can_faults(std::uint64_t t, const FrameSink& tx) {
  // A bus-off counts as a CAN fault event at every tick that sees it, and at
  // the tick after one that began and ended in between (the next received
  // frame ends it): FaultCode 9 is then held 100 ms, as for a transmit failure.
  const std::uint32_t bus_off_events = tx.bus_off_events();
  if (tx.bus_off() || bus_off_events != bus_off_events_seen_) {
    have_tx_failure_ = true;
    last_tx_failure_us_ = t;
  }
  bus_off_events_seen_ = bus_off_events;
  report_.conditions.can_fault = have_tx_failure_ && t >= last_tx_failure_us_ &&
                                 (t - last_tx_failure_us_) < kConditionHoldUs;
}

void ControlTask::build_inputs(std::uint64_t t) {
  core::EstimatorInputs& in = report_.inputs;
  in = core::EstimatorInputs{};
  in.time_us = t;
  in.yaw_rate_radps = yaw_rate().aligned;
  in.yaw_rate_valid = yaw_rate().usable;
  in.lat_accel_mps2 = lat_accel().aligned;
  in.lat_accel_valid = lat_accel().usable;
  in.long_accel_mps2 = long_accel().aligned;
  in.long_accel_valid = long_accel().usable;
  float ratio = params().vehicle.steering_ratio;
  if (!finite(ratio) || ratio < 1.0f) ratio = 1.0f;
  in.road_wheel_angle_rad = steering_wheel_angle().aligned / ratio;
  in.steering_valid = steering_wheel_angle().usable;
  for (int i = 0; i < 4; ++i) {
    in.wheel_speed_radps[i] = wheel_speed(i).aligned;
    in.wheel_speed_valid[i] = wheel_speed(i).usable;
    in.motor_current_a[i] = motor_current(i).aligned;
    in.motor_current_valid[i] = motor_current(i).usable;
  }
  in.ground_speed_mps = ground_speed().aligned;
  in.ground_speed_valid = ground_speed().usable;
}

bool ControlTask::update_reinit(std::uint64_t t) {
  // Re-initialise the observer when its inputs return after a long outage:
  // its states were not propagated meanwhile and are worth nothing.
  const bool beta_ok = beta_inputs_present(report_.conditions);
  if (!beta_ok) {
    if (!beta_inputs_missing_) {
      beta_inputs_missing_ = true;
      beta_inputs_missing_since_us_ = t;
    }
  } else {
    if (beta_inputs_missing_ && started_ && t - beta_inputs_missing_since_us_ >= kReinitAfterMissingUs) {
      estimator_.reset();
      if (linear_ != nullptr) linear_->reset();
      ++stats_.estimator_resets;
    }
    beta_inputs_missing_ = false;
  }
  if (!started_) {
    started_ = true;
    beta_inputs_missing_since_us_ = t;
  }
  return beta_ok;
}

void ControlTask::run_estimators(bool beta_ok) {
  StatusConditions& c = report_.conditions;
  const core::EstimatorInputs& in = report_.inputs;
  core::EstimatorOutputs& out = report_.outputs;
  estimator_.step(in, out);  // its outputs guarded (core::guard_outputs)
  c.numeric_guard = out.status.flags.numeric_guard;
  // Inputs excluded as implausible (this period's, from the estimator) count
  // as missing for the published status. They do not count for the
  // re-initialisation rule (update_reinit): the estimator keeps propagating
  // what it can without them (its observer restarts by itself when they
  // return), and its identified states (offsets, mu, cornering stiffness) do
  // not depend on an excluded input's values. (Counting them re-initialised
  // the estimator after the recorded drive's one steering spike, and the
  // re-identified cornering stiffness then left beta 16 deg off.)
  const std::uint16_t mask = out.excluded_inputs;
  c.implausible = mask;
  c.any_wheel_plausible = false;
  for (int i = 0; i < 4; ++i) {
    if (wheel_speed(i).usable && (mask & core::kExWheel(i)) == 0u) c.any_wheel_plausible = true;
  }

  report_.has_linear = (linear_ != nullptr);
  report_.beta_linear_rad = 0.0f;
  report_.beta_linear_valid = false;
  if (linear_ != nullptr) {
    core::EstimatorOutputs lo;
    linear_->step(in, lo);
    report_.beta_linear_rad = lo.beta_rad;
    report_.beta_linear_valid = lo.status.flags.beta_valid && beta_ok;
  }
}

void ControlTask::account_exec_time(std::uint64_t t, std::uint64_t start_us, const ExecClock* clock) {
  ++stats_.cycles;
  const std::uint64_t end_us = (clock != nullptr) ? clock->now_us() : 0u;
  const std::uint64_t exec_us = (end_us >= start_us) ? end_us - start_us : 0u;
  stats_.exec_time_last_us = exec_us;
  if (exec_us > stats_.exec_time_max_us) stats_.exec_time_max_us = exec_us;
  account_data_age(t, exec_us);
  if (exec_us > period_us(params())) {
    ++stats_.overruns;
    have_overrun_ = true;
    last_overrun_us_ = t;
  }
}

void ControlTask::account_data_age(std::uint64_t t, std::uint64_t exec_us) {
  // The oldest instant among the usable inputs (of the expected frames: an
  // input the vehicle does not have is never usable).
  bool any = false;
  bool held = false;
  std::uint64_t oldest = 0;
  const std::uint64_t t_ref = t > align_delay_us_ ? t - align_delay_us_ : 0u;
  for (const Sample& s : samples_) {
    if (!s.usable) continue;
    if (!any || s.instant_us < oldest) oldest = s.instant_us;
    if (s.instant_us < t_ref) held = true;
    any = true;
  }
  if (held) ++stats_.align_held_ticks;
  const std::uint64_t send_us = t + exec_us;  // the frames are sent within the execution time
  report_.data_age_valid = any;
  report_.data_age_us = (any && send_us >= oldest) ? send_us - oldest : 0u;
  if (!any) return;
  stats_.data_age_last_us = report_.data_age_us;
  if (report_.data_age_us > stats_.data_age_max_us) stats_.data_age_max_us = report_.data_age_us;
}

void ControlTask::tick(std::uint64_t tick_time_us, FrameSource& rx, FrameSink& tx,
                       const ExecClock* clock) {
  const std::uint64_t start_us = (clock != nullptr) ? clock->now_us() : 0u;
  const std::uint64_t t = tick_time_us;
  report_.tick_time_us = t;
  if (started_ && t < last_tick_us_) {
    restart_after_time_jump(t);
  }
  last_tick_us_ = t;

  drain(t, rx);
  measure_phases(t);
  refresh_samples(t);
  build_conditions(t);
  note_can_faults(t, tx);
  build_inputs(t);
  const bool beta_ok = update_reinit(t);
  run_estimators(beta_ok);
  report_.decision = decide_status(report_.conditions);
  publish(t, tx);
  account_exec_time(t, start_us, clock);
}

void ControlTask::publish(std::uint64_t t, FrameSink& tx) {
  const core::EstimatorOutputs& out = report_.outputs;
  const StatusDecision& d = report_.decision;

  protocol::BetaMuSignals& bm = report_.beta_mu;
  bm.body_slip_angle_rad = out.beta_rad;
  bm.road_friction = out.mu;
  bm.vehicle_speed_mps = out.speed_mps;
  // The estimator's BETA_MU bits (core/status.hpp); BetaValid also needs the
  // inputs, Degraded is the task's.
  bm.status.value = core::frame_status_bits(out.status.value, core::kBetaMuShift);
  bm.status.flags.beta_valid = bm.status.flags.beta_valid && d.beta_inputs_ok;
  bm.status.flags.degraded = d.degraded;

  protocol::ObserverStateSignals& os = report_.observer_state;
  os.yaw_rate_estimate_radps = out.yaw_rate_est_radps;
  os.front_slip_angle_rad = out.alpha_front_rad;
  os.rear_slip_angle_rad = out.alpha_rear_rad;
  os.fault_code = static_cast<std::uint8_t>(d.fault_code);

  protocol::FrictionDetailSignals& fd = report_.friction_detail;
  fd = friction_detail_signals(out, bm.status.flags.mu_identified);

  protocol::pack_beta_mu(bm, counter_beta_mu_, report_.frames[0]);
  counter_beta_mu_ = protocol::next_counter(counter_beta_mu_);
  protocol::pack_observer_state(os, counter_observer_state_, report_.frames[1]);
  counter_observer_state_ = protocol::next_counter(counter_observer_state_);
  protocol::pack_friction_detail(fd, counter_friction_detail_, report_.frames[2]);
  counter_friction_detail_ = protocol::next_counter(counter_friction_detail_);
  report_.frame_count = kTxFramesPerTick;

  // BETAMU_INFO after the every-tick frames: at the first tick, then each
  // kInfoPeriodUs of tick time on the grid the first tick began (ticks skipped
  // by missed deadlines do not move it; a tick that finds it due a whole
  // period late or more, after a gap of the tick times, starts the grid again
  // from itself). Tick time only: deterministic in replay.
  report_.info = info_;
  report_.info_sent = !info_started_ || t >= next_info_us_;
  if (report_.info_sent) {
    if (!info_started_ || t - next_info_us_ >= kInfoPeriodUs) {
      next_info_us_ = t + kInfoPeriodUs;
    } else {
      next_info_us_ += kInfoPeriodUs;
    }
    info_started_ = true;
    protocol::pack_betamu_info(info_, counter_info_, report_.frames[kTxFramesPerTick]);
    counter_info_ = protocol::next_counter(counter_info_);
    report_.frame_count = kTxFramesPerTick + 1u;
    ++stats_.info_frames;
  }

  for (std::uint32_t i = 0; i < report_.frame_count && i < kMaxTxFramesPerTick; ++i) {
    ++stats_.tx_frames;
    if (!tx.send(report_.frames[i])) {
      ++stats_.tx_failures;
      have_tx_failure_ = true;
      last_tx_failure_us_ = t;
    }
  }
}

}  // namespace betamu::task
