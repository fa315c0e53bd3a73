// The fixed-rate control task: the same code on the ECU, in betamu-linux and in
// betamu-replay. Each tick it
//   1. drains the frames received before the tick through the receive checks
//      (protocol::RxCheckTable), ignoring frames of inputs the vehicle does not
//      have (params.inputs.*) and identifiers outside the matrix;
//   2. keeps each input's last accepted sample with its receive time (age);
//   3. derives the estimator's inputs (road-wheel angle = steering-wheel angle
//      / steering_ratio; a signal is usable while its frame is <= 100 ms old and
//      its Valid bit is 1);
//   4. steps the estimation core (and, optionally, a shadow linear-baseline
//      estimator on the same inputs, never published);
//   5. decides Degraded / BetaValid / MuIdentified / FaultCode by the status
//      table of the CAN matrix (docs/can-protocol.md; see status.hpp);
//   6. publishes BETA_MU, OBSERVER_STATE and FRICTION_DETAIL, in that order,
//      with their alive counters and CRC, and after them BETAMU_INFO (software
//      version, configuration hash) at the first tick and then once a second
//      of tick time;
//   7. measures its own execution time and counts overruns.
// No heap, no exceptions, bounded loops; single-precision float.
#pragma once

#include <cstdint>

#include "betamu/core/estimator.hpp"
#include "betamu/hal/can_frame.hpp"
#include "betamu/params.hpp"
#include "betamu/params_hash.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/frame_table.hpp"
#include "betamu/protocol/rx_check.hpp"
#include "betamu/task/status.hpp"

namespace betamu::task {

/// Where the task's received frames come from (a HAL CAN backend, a log).
class FrameSource {
 public:
  /// Takes the next received frame that belongs to this tick (received no
  /// later than the tick's time). Non-blocking: returns false when none is
  /// pending. On true, every member of `out` is written (the task reuses one
  /// frame object for a tick's frames).
  virtual bool next(hal::TimedCanFrame& out) = 0;

 protected:
  ~FrameSource() = default;
};

/// Where the task's frames go.
class FrameSink {
 public:
  /// Queues one frame for transmission. Returns false on a transmit failure.
  virtual bool send(const hal::CanFrame& frame) = 0;
  /// The CAN controller is bus-off.
  virtual bool bus_off() const { return false; }
  /// Transitions into bus-off so far (wraps): a bus-off that began and ended
  /// between two ticks (the next data frame ends it) still counts.
  virtual std::uint32_t bus_off_events() const { return 0u; }

 protected:
  ~FrameSink() = default;
};

/// The monotonic clock the task measures its execution time with (the HAL
/// clock on the ECU and on Linux, the virtual clock in replay).
class ExecClock {
 public:
  virtual std::uint64_t now_us() const = 0;  ///< monotonic time, us

 protected:
  ~ExecClock() = default;
};

inline constexpr std::uint32_t kMaxFramesPerTick = 256;  ///< drain bound per tick
/// Frames published every tick: BETA_MU, OBSERVER_STATE, FRICTION_DETAIL (the
/// frame table's every-tick output rows, in order). Three fill bxCAN's three
/// transmit mailboxes; BETAMU_INFO, the fourth frame of one tick a second,
/// waits in the driver's software transmit queue (docs/ecu.md).
inline constexpr std::uint32_t kTxFramesPerTick = protocol::tx_frames_per_tick();
static_assert(kTxFramesPerTick == 3u, "BETA_MU, OBSERVER_STATE, FRICTION_DETAIL");
/// The most frames one tick publishes: the every-tick frames and BETAMU_INFO.
inline constexpr std::uint32_t kMaxTxFramesPerTick = kTxFramesPerTick + 1u;
/// BETAMU_INFO (0x202) goes out at the first tick and then whenever this much
/// tick time has passed since the previous one was due, us: the frame table's
/// (and the DBC's GenMsgCycleTime) 1000 ms. Tick time, not a wall clock, so a
/// replay publishes it on the same ticks every time (every 100th tick at the
/// default 10 ms period).
inline constexpr std::uint64_t kInfoPeriodUs = protocol::tx_row(protocol::kIdBetamuInfo).period_us;
static_assert(kInfoPeriodUs == 1000000u, "the CAN matrix: once a second");
inline constexpr std::uint64_t kConditionHoldUs = 100000;  ///< codes 5, 7, 9 stay this long, us
/// The observer is re-initialised (Estimator::reset) when its inputs return
/// after IMU, steering or speed were missing for at least this long, us.
inline constexpr std::uint64_t kReinitAfterMissingUs = 500000;

/// Input alignment (docs/control-task.md, "Input alignment"). The estimator
/// sees every signal as it was a constant alignment delay D before the tick,
/// linearly interpolated between its last two accepted samples: all signals
/// then refer to the same instant whichever sender phase they have, and a
/// frame that arrives just after a tick instead of just before it changes the
/// input by the jitter's share of one sample step, not by a whole step (the
/// live chain ticks at another phase than the replay). D interpolates (rather
/// than holds) a signal while D is at least the age of its newest sample at
/// the tick; the smallest such D is the oldest sender's phase behind the tick
/// plus its jitter, which the task measures at start-up (kAlignWindowUs) and
/// then keeps for the task's life, so the estimator's step stays one period.
///
/// D before it is chosen, and its largest value, us: one sender period (the
/// CAN matrix's 10 ms cycle of every input frame). A sender whose frames
/// straddle the tick (some just before it, some just after) has newest
/// samples aged about 0 or about one period; no D covers both, and one period
/// holds either kind by at most its jitter (the behaviour before D was
/// measured, when it was always this value).
inline constexpr std::uint64_t kAlignDelayMaxUs = 10000;
/// The start-up window, us of tick time: from the first tick at which every
/// expected input frame is fresh (seen and at most 30 ms old), the age of each
/// one's newest sample is measured at every tick at which they all are, and D
/// is chosen at the first tick this long after the window began. One second
/// is 100 samples of each 10 ms sender: its jitter is uniform-like (task
/// scheduling, arbitration), so the largest of 100 ages lies within about 1 %
/// of the jitter range of its true largest value; and the start of a drive
/// (the car standing or rolling off) is where a one-time change of D, which
/// moves the inputs' instant forward once by kAlignDelayMaxUs - D, costs
/// least.
inline constexpr std::uint64_t kAlignWindowUs = 1000000;
/// The margin added to the largest measured age, us: 1 ms is about four
/// frame times at the matrix's 500 kbit/s (a DLC-8 standard frame is at most
/// 135 bits with stuffing, 270 us), i.e. one frame's wait for the frame on the
/// bus and three more higher-priority frames than the window saw, or a
/// sender's task jitter 1 ms beyond what it showed in the window. A frame
/// later than D is not lost: it is held at its newest sample, off by its
/// lateness beyond D (counted in TaskStatistics::align_held_ticks), as any
/// late frame was with D = one period. With it the data age is the oldest
/// sender's phase plus its jitter plus 1 ms, within the target of the phase
/// spread + 2 ms (docs/performance.md, "Data age").
inline constexpr std::uint64_t kAlignMarginUs = 1000;
/// Use the delay chosen from the measured phases (true), or keep one sender
/// period (false: the data age stays 10 ms; the phases are still measured
/// and the chosen value reported in TaskStatistics::align_delay_chosen_us).
/// The trade, measured (docs/performance.md, "Data age"): a shorter D is a
/// younger estimate but interpolates each signal at another weight between
/// its samples, i.e. filters it differently; the recorded drive's beta RMS is
/// 0.350 deg at D = 10 ms and 0.395 deg at its chosen 9 ms.
inline constexpr bool kAlignUseMeasuredDelay = false;
/// A newest sample older than this at a tick of the window is a lost frame
/// (or a sender slower than the matrix's 10 ms), not a phase: it is not
/// measured, us (one period plus the margin: a straddling sender's newest
/// sample is at most one period plus its jitter old, and is measured).
inline constexpr std::uint64_t kAlignPhaseMaxUs = kAlignDelayMaxUs + kAlignMarginUs;
/// Two samples further apart than this are not interpolated (a gap): the
/// latest one is used as it is, us.
inline constexpr std::uint64_t kAlignMaxGapUs = 30000;

/// Last accepted sample of one input signal.
struct Sample {
  float value = 0.0f;        ///< physical value of the last accepted frame, SI units
  bool valid_bit = false;    ///< the signal's Valid bit in its last accepted frame
  bool usable = false;       ///< this tick: frame <= 100 ms old and Valid bit 1
  std::uint64_t age_us = 0;  ///< this tick's time minus the frame's receive time, us (0 if never)
  std::uint64_t rx_us = 0;   ///< receive time of the last accepted frame, us
  float prev_value = 0.0f;   ///< the accepted sample before it, SI units
  std::uint64_t prev_rx_us = 0;  ///< its receive time, us
  bool have_prev = false;    ///< prev_value holds a sample with Valid bit 1
  float aligned = 0.0f;      ///< this tick: the value at tick - D (see above), SI units
  /// This tick: the instant `aligned` describes, us: tick - D when it is
  /// interpolated, else the receive time of the sample it holds.
  std::uint64_t instant_us = 0;
};

/// Statistics since init(). Counters wrap at their type's limit.
struct TaskStatistics {
  std::uint64_t cycles = 0;             ///< ticks run
  std::uint64_t overruns = 0;           ///< ticks whose execution exceeded the period, plus missed deadlines
  std::uint64_t exec_time_last_us = 0;  ///< execution time of the last tick, us
  std::uint64_t exec_time_max_us = 0;   ///< longest execution time, us
  std::uint32_t accepted[protocol::kRxMsgCount] = {};  ///< frames accepted per input
  std::uint32_t rejected[protocol::kRxMsgCount] = {};  ///< frames rejected per input (CRC, counter, DLC)
  std::uint32_t ignored[protocol::kRxMsgCount] = {};   ///< frames of inputs the vehicle does not have
  std::uint32_t unknown_frames = 0;     ///< identifiers outside the matrix's inputs
  std::uint32_t drain_limit_hits = 0;   ///< ticks that left frames for later (> kMaxFramesPerTick)
  std::uint32_t tx_frames = 0;          ///< frames handed to the sink
  std::uint32_t info_frames = 0;        ///< BETAMU_INFO frames among them
  std::uint32_t tx_failures = 0;        ///< frames the sink refused
  std::uint32_t estimator_resets = 0;   ///< observer re-initialisations after long outages (and time jumps back)
  std::uint32_t time_jumps_back = 0;    ///< ticks whose time was before the previous tick's (receive state restarted)
  std::uint64_t align_delay_us = kAlignDelayMaxUs;  ///< the alignment delay D in use, us
  bool align_chosen = false;            ///< D has been chosen from the measured phases
  std::uint64_t align_delay_chosen_us = 0;  ///< the D chosen (in use when kAlignUseMeasuredDelay), us
  std::uint64_t align_chosen_at_us = 0; ///< the tick time it was chosen at, us
  /// Per input frame: the largest age of its newest sample at the start-up
  /// window's ticks, us (0: not measured).
  std::uint64_t align_phase_max_us[protocol::kRxMsgCount] = {};
  std::uint64_t align_held_ticks = 0;   ///< ticks at which a usable input was held, not interpolated at tick - D
  std::uint64_t data_age_last_us = 0;   ///< the last tick's data age (TickReport::data_age_us), us
  std::uint64_t data_age_max_us = 0;    ///< the largest data age, us
};

/// What one tick computed and published.
struct TickReport {
  std::uint64_t tick_time_us = 0;       ///< the tick's time, us
  core::EstimatorInputs inputs;         ///< what the estimator was given
  core::EstimatorOutputs outputs;       ///< what it returned (after the task's finite guard)
  bool has_linear = false;              ///< a shadow linear estimator ran
  float beta_linear_rad = 0.0f;         ///< its beta, rad (0 when none)
  bool beta_linear_valid = false;       ///< its BetaValid (with the same input gating)
  std::uint64_t frame_age_us[protocol::kRxMsgCount] = {};  ///< age of each input's last accepted frame, us
  bool frame_seen[protocol::kRxMsgCount] = {};             ///< a frame of that input was accepted
  std::uint64_t align_delay_us = 0;     ///< the alignment delay D of this tick, us
  /// The data age: the BETA_MU send time (tick time + execution time) minus
  /// the oldest instant the estimator's usable inputs describe, us (D when
  /// every one is interpolated; 0 when none is usable, data_age_valid 0).
  std::uint64_t data_age_us = 0;
  bool data_age_valid = false;          ///< some input was usable, data_age_us is one
  StatusConditions conditions;          ///< the status table's inputs
  StatusDecision decision;              ///< the status table's result
  protocol::BetaMuSignals beta_mu;      ///< published BETA_MU signals
  protocol::ObserverStateSignals observer_state;  ///< published OBSERVER_STATE signals
  protocol::FrictionDetailSignals friction_detail;  ///< published FRICTION_DETAIL signals
  bool info_sent = false;               ///< this tick published BETAMU_INFO
  protocol::BetamuInfoSignals info;     ///< the task's BETAMU_INFO signals (every tick, sent or not)
  /// The published frames, in order: BETA_MU, OBSERVER_STATE, FRICTION_DETAIL,
  /// then BETAMU_INFO when info_sent; frame_count of them.
  hal::CanFrame frames[kMaxTxFramesPerTick];
  std::uint32_t frame_count = 0;        ///< kTxFramesPerTick, or + 1 with BETAMU_INFO
};

/// FRICTION_DETAIL's signals from the (guarded) estimator outputs: the values
/// and bits as they are, except MuHeld, which is 1 only while the published
/// MuIdentified (mu_identified) is 1.
protocol::FrictionDetailSignals friction_detail_signals(const core::EstimatorOutputs& o,
                                                        bool mu_identified);

class ControlTask {
 public:
  /// (Re)initialises everything from p. shadow_linear, when not null, is an
  /// estimator the task initialises with a copy of p whose observer.model is
  /// Linear and steps on the same inputs; the caller owns its storage (the ECU
  /// passes null and saves the memory). BETAMU_INFO's signals are fixed here:
  /// the software version (kSwVersion*) and the low 24 bits of
  /// config_hash(p) (FNV-1a-64, betamu/params_hash.hpp).
  void init(const Params& p, core::Estimator* shadow_linear = nullptr) {
    init(p, shadow_linear, betamu::config_hash(p));
  }
  /// The same with the configuration hash given: it must be config_hash(p).
  /// The production ECU image passes its build-time kBuildConfigHash, which a
  /// static_assert there proves equal to config_hash(kBuildParams), and so
  /// carries no hash code of its own.
  void init(const Params& p, core::Estimator* shadow_linear, std::uint64_t hash);

  /// The BETAMU_INFO signals the task publishes (known from init on).
  const protocol::BetamuInfoSignals& info() const { return info_; }
  /// The full configuration hash of the parameters in use (config_hash(params())).
  std::uint64_t config_hash() const { return config_hash_; }

  /// One control period at tick_time_us (monotonic, us; strictly increasing:
  /// a time before the previous tick's restarts the receive state and the
  /// estimator as after an outage, docs/control-task.md).
  /// clock may be null (execution time then counts as 0).
  void tick(std::uint64_t tick_time_us, FrameSource& rx, FrameSink& tx, const ExecClock* clock);

  /// The scheduler reports that `missed` periods passed without a tick
  /// (a late wake-up): they count as overruns and set FaultCode 7.
  void note_missed_deadlines(std::uint32_t missed, std::uint64_t now_us);

  /// The caller knows that the task did not run and its inputs were not
  /// observed since since_us (betamu-replay across a gap of the log, see
  /// docs/control-task.md): the inputs count as missing since then, so the
  /// observer is re-initialised, as after any outage of at least
  /// kReinitAfterMissingUs, once they are all usable again. No effect before
  /// the first tick.
  void note_outage(std::uint64_t since_us);

  const TickReport& last() const { return report_; }
  const TaskStatistics& stats() const { return stats_; }
  const protocol::RxCheckTable& rx_checks() const { return rx_; }
  /// The parameters (the estimator's one copy).
  const Params& params() const { return estimator_.params(); }

  /// Last sample of each signal (this tick's ages).
  const Sample& yaw_rate() const { return sample(protocol::RxSignal::YawRate); }
  const Sample& lat_accel() const { return sample(protocol::RxSignal::LatAccel); }
  const Sample& long_accel() const { return sample(protocol::RxSignal::LongAccel); }
  const Sample& steering_wheel_angle() const {
    return sample(protocol::RxSignal::SteeringWheelAngle);
  }
  const Sample& wheel_speed(int wheel) const {
    return samples_[slot(protocol::RxSignal::WheelSpeedFL) + static_cast<std::uint32_t>(wheel & 3)];
  }
  const Sample& motor_current(int wheel) const {
    return samples_[slot(protocol::RxSignal::MotorCurrentFL) +
                    static_cast<std::uint32_t>(wheel & 3)];
  }
  const Sample& ground_speed() const { return sample(protocol::RxSignal::GroundSpeed); }
  /// The sample of one input signal (the frame table's slots).
  const Sample& sample(protocol::RxSignal s) const { return samples_[slot(s)]; }

  /// The input is configured on this vehicle (IMU and steering always are).
  bool expected(protocol::RxMsg msg) const;

 private:
  void drain(std::uint64_t tick_time_us, FrameSource& rx);
  void accept(const hal::CanFrame& frame, protocol::RxMsg msg, std::uint64_t rx_time_us);
  void refresh_samples(std::uint64_t tick_time_us);
  /// The start-up window: each expected frame's newest-sample age, and D at its end.
  void measure_phases(std::uint64_t tick_time_us);
  void build_conditions(std::uint64_t tick_time_us);
  /// Bus-off and transmit failures: the CAN fault condition (code 9, held).
  void note_can_faults(std::uint64_t tick_time_us, const FrameSink& tx);
  /// The estimator's inputs from this tick's aligned samples (report_.inputs).
  void build_inputs(std::uint64_t tick_time_us);
  /// The re-initialisation after a long outage of IMU, steering or speed;
  /// returns beta_inputs_present of this tick's conditions.
  bool update_reinit(std::uint64_t tick_time_us);
  /// Steps the estimator (and the shadow) on report_.inputs; the numeric
  /// guard and the implausible inputs into the conditions.
  void run_estimators(bool beta_ok);
  /// Execution time and overrun accounting at the end of a tick.
  void account_exec_time(std::uint64_t tick_time_us, std::uint64_t start_us, const ExecClock* clock);
  /// This tick's data age from the oldest described instant and the execution time.
  void account_data_age(std::uint64_t tick_time_us, std::uint64_t exec_us);
  void publish(std::uint64_t tick_time_us, FrameSink& tx);
  void restart_after_time_jump(std::uint64_t tick_time_us);

  core::Estimator estimator_;
  core::Estimator* linear_ = nullptr;
  protocol::RxCheckTable rx_;

  static constexpr std::uint32_t slot(protocol::RxSignal s) {
    return static_cast<std::uint32_t>(s) < protocol::kRxSignalCount ? static_cast<std::uint32_t>(s)
                                                                     : 0u;
  }
  Sample& sample_mut(protocol::RxSignal s) { return samples_[slot(s)]; }
  void clear_receive_state();

  Sample samples_[protocol::kRxSignalCount];  ///< one per input signal, the frame table's slots
  std::uint64_t frame_rx_us_[protocol::kRxMsgCount] = {};  ///< receive time of last accepted frame
  bool frame_seen_[protocol::kRxMsgCount] = {};
  std::uint64_t last_rx_time_us_ = 0;  ///< monotone receive-time guard

  std::uint8_t counter_beta_mu_ = 0;
  std::uint8_t counter_observer_state_ = 0;
  std::uint8_t counter_friction_detail_ = 0;
  std::uint8_t counter_info_ = 0;

  protocol::BetamuInfoSignals info_;     ///< fixed at init
  std::uint64_t config_hash_ = 0;        ///< config_hash(params())
  bool info_started_ = false;            ///< BETAMU_INFO has been due once (the first tick)
  std::uint64_t next_info_us_ = 0;       ///< tick time from which the next BETAMU_INFO is due, us

  bool have_overrun_ = false;
  std::uint64_t last_overrun_us_ = 0;
  bool have_tx_failure_ = false;
  std::uint64_t last_tx_failure_us_ = 0;  ///< last transmit failure or bus-off seen, us
  std::uint32_t bus_off_events_seen_ = 0;  ///< the sink's bus-off count at the last tick
  std::uint64_t last_tick_us_ = 0;         ///< the previous tick's time, us

  std::uint64_t align_delay_us_ = kAlignDelayMaxUs;  ///< D, us
  bool align_window_started_ = false;     ///< the start-up window is under way
  std::uint64_t align_window_start_us_ = 0;  ///< its first tick, us

  bool beta_inputs_missing_ = true;
  std::uint64_t beta_inputs_missing_since_us_ = 0;
  bool started_ = false;

  TickReport report_;
  TaskStatistics stats_;
};

}  // namespace betamu::task
