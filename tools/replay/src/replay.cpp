#include "betamu/replay/replay.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <map>
#include <memory>

#include "betamu/core/estimator.hpp"

namespace betamu::replay {

namespace {

/// A stretch of the log between restarts: its first frame's time (the grid's
/// origin), its latest timestamp (the last tick is at or before it) and its
/// records (in file order, from `begin`).
struct Segment {
  std::uint64_t first_us = 0;
  std::uint64_t last_us = 0;
  std::uint64_t begin = 0;      ///< index of its first record in the file
  bool backwards = false;       ///< the clock jumped back into it
};

/// Is b more than kRestartGapUs away from a, either way?
bool is_restart(std::uint64_t a, std::uint64_t b) {
  return b > a ? b - a > kRestartGapUs : a - b > kRestartGapUs;
}

/// The control task's frame source: the records in file order, each
/// delivered when its timestamp is at or before the tick's time (one record
/// of look-ahead waits for a later tick).
class StreamSource : public task::FrameSource {
 public:
  explicit StreamSource(canlog::RecordSource& in) : in_(in) {}
  std::uint64_t limit_us = 0;
  std::uint64_t skipped_fd = 0;
  std::uint64_t skipped_error = 0;
  std::uint64_t delivered = 0;
  std::uint64_t read = 0;        ///< records taken from the input so far
  std::uint64_t unknown_unlisted = 0;
  std::map<std::uint32_t, std::uint64_t> unknown;  ///< unknown identifiers -> frames

  /// The look-ahead record, reading one if none is held; false at the end.
  bool peek() {
    if (have_) return true;
    if (!in_.next(rec_)) return false;
    ++read;
    have_ = true;
    return true;
  }

  /// Drops (counts) the held record: a record of a segment that ended.
  void drop() {
    if (have_) count(rec_, false);
    have_ = false;
  }

  bool next(hal::TimedCanFrame& out) override {
    while (peek()) {
      if (rec_.time_us > limit_us) return false;
      have_ = false;
      if (!count(rec_, true)) continue;
      out.time_us = rec_.time_us;
      out.frame = rec_.frame;
      return true;
    }
    return false;
  }

 private:
  /// Counts a record; true when it is a classic frame to hand to the task.
  bool count(const canlog::RecordView& r, bool deliver) {
    if (r.error_frame) {
      ++skipped_error;
      return false;
    }
    if (r.frame.fd) {
      ++skipped_fd;
      return false;
    }
    ++delivered;
    if (r.frame.extended || r.frame.remote ||
        protocol::rx_msg_of(r.frame.id) == protocol::RxMsg::Count) {
      const std::uint32_t key = r.frame.id | (r.frame.extended ? 0x80000000u : 0u);
      const auto it = unknown.find(key);
      if (it != unknown.end()) {
        ++it->second;
      } else if (unknown.size() < kMaxListedUnknownIds) {
        unknown.emplace(key, 1u);
      } else {
        ++unknown_unlisted;
      }
    }
    return deliver;
  }

  canlog::RecordSource& in_;
  canlog::RecordView rec_;
  bool have_ = false;
};

class CollectSink : public task::FrameSink {
 public:
  static constexpr std::size_t kCap = 16;  ///< more than kTxFramesPerTick
  hal::CanFrame frames[kCap];
  std::size_t n = 0;
  bool send(const hal::CanFrame& f) override {
    if (n < kCap) frames[n++] = f;
    return true;
  }
};

/// The virtual clock: execution takes no time, so replay is deterministic.
class VirtualClock : public task::ExecClock {
 public:
  std::uint64_t now = 0;
  std::uint64_t now_us() const override { return now; }
};

/// Collects every tick and sent frame (run_replay).
class VectorSink : public TickSink {
 public:
  explicit VectorSink(ReplayResult& out) : out_(out) {}
  bool begin(std::string_view iface) override {
    iface_.assign(iface.data(), iface.size());
    return true;
  }
  bool on_tick(const ReplayTick& tick, const hal::CanFrame* sent, std::size_t n) override {
    out_.ticks.push_back(tick);
    for (std::size_t i = 0; i < n; ++i) {
      canlog::LogRecord r;
      r.time_us = tick.time_us;
      r.iface = iface_;
      r.frame = sent[i];
      out_.sent.push_back(r);
    }
    return true;
  }

 private:
  ReplayResult& out_;
  std::string iface_;
};

}  // namespace

bool replay_stream(canlog::RecordSource& records, const ReplayOptions& options, TickSink* sink,
                   ReplayResult& out, std::string& error) {
  out = ReplayResult{};
  const std::uint64_t period = period_us(options.params);
  if (period == 0) {
    error = "control period is 0";
    return false;
  }
  // Pass 1: the whole log is read (a bad line fails here, before any tick)
  // and cut into segments. Memory: one Segment per restart, none per record.
  std::vector<Segment> segments;
  std::string first_iface;
  {
    canlog::RecordView r;
    std::uint64_t n = 0;
    std::uint64_t latest = 0;
    while (records.next(r)) {
      if (n == 0) {
        first_iface.assign(r.iface.data(), r.iface.size());
        segments.push_back(Segment{r.time_us, r.time_us, 0, false});
        latest = r.time_us;
      } else if (is_restart(latest, r.time_us)) {
        out.gaps.push_back(ReplayGap{latest, r.time_us});
        segments.push_back(Segment{r.time_us, r.time_us, n, r.time_us < latest});
        latest = r.time_us;
      } else if (r.time_us > latest) {
        latest = r.time_us;
        segments.back().last_us = latest;
      } else if (r.time_us < latest) {
        ++out.late_frames;
      }
      ++n;
    }
    if (!records.error().empty()) {
      error = records.error();
      return false;
    }
    out.records = n;
  }
  if (segments.empty()) {
    error = "no CAN frames in the log";
    return false;
  }
  if (!records.rewind()) {
    error = records.error();
    return false;
  }

  // The estimators are large: keep them off the stack.
  auto task = std::make_unique<task::ControlTask>();
  auto linear = std::make_unique<core::Estimator>();
  task->init(options.params, options.linear_baseline ? linear.get() : nullptr);

  if (sink != nullptr && !sink->begin(first_iface)) {
    error = "output error";
    return false;
  }

  // Pass 2: the ticks.
  StreamSource src(records);
  CollectSink frames;
  VirtualClock clock;
  ReplayTick rt;
  std::uint64_t last_tick_us = 0;
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const Segment& seg = segments[s];
    if (s > 0) {
      // Records of the segment before that no tick took (stamped after its
      // last tick, or left by the drain limit): after a jump forwards they
      // are delivered at the first tick after the gap, as any frame stamped
      // before a tick; after a jump back they would be stamped after every
      // tick of this segment, and are counted, not delivered.
      if (seg.backwards) {
        while (src.peek() && src.read <= seg.begin) src.drop();
      }
      task->note_outage(last_tick_us);
    }
    const std::uint64_t n = (seg.last_us - seg.first_us) / period + 1;
    for (std::uint64_t k = 0; k < n; ++k) {
      const std::uint64_t t = seg.first_us + k * period;
      src.limit_us = t;
      clock.now = t;
      frames.n = 0;
      task->tick(t, src, frames, &clock);
      rt.time_us = t;
      rt.report = task->last();
      ++out.tick_count;
      if (rt.report.beta_mu.status.flags.beta_valid) ++out.beta_valid_ticks;
      if (rt.report.beta_mu.status.flags.mu_identified) ++out.mu_identified_ticks;
      ++out.fault_code_ticks[static_cast<unsigned>(rt.report.observer_state.fault_code) & 0x0Fu];
      if (sink != nullptr && !sink->on_tick(rt, frames.frames, frames.n)) {
        error = "output error";
        return false;
      }
      last_tick_us = t;
    }
  }
  // Records after the last tick (stamped after it, or left by the drain
  // limit) are still counted.
  while (src.peek()) src.drop();
  if (!records.error().empty()) {
    // The log changed between the passes (or could not be read again).
    error = records.error();
    return false;
  }
  if (src.read != out.records) {
    error = "the log changed while it was replayed";
    return false;
  }
  out.skipped_fd = src.skipped_fd;
  out.skipped_error = src.skipped_error;
  out.delivered = src.delivered;
  out.stats = task->stats();
  out.rx = task->rx_checks();
  for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
    out.expected[i] = task->expected(static_cast<protocol::RxMsg>(i));
  }
  out.unknown_ids.assign(src.unknown.begin(), src.unknown.end());
  out.unknown_ids_unlisted = src.unknown_unlisted;
  return true;
}

bool run_replay(const std::vector<canlog::LogRecord>& records, const ReplayOptions& options,
                ReplayResult& out, std::string& error) {
  if (records.empty()) {
    out = ReplayResult{};
    error = "no CAN frames in the log";
    return false;
  }
  canlog::VectorRecordSource src(records);
  ReplayResult r;
  VectorSink sink(r);
  const bool ok = replay_stream(src, options, &sink, r, error);
  // replay_stream reset r before the ticks were collected into it: keep them.
  out = std::move(r);
  return ok;
}

std::string format_time_s(std::uint64_t time_us) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%" PRIu64 ".%06" PRIu64, time_us / 1000000u,
                time_us % 1000000u);
  return buf;
}

namespace {
// The estimator's diagnostics (BETAMU_ESTIMATOR_DIAGNOSTICS, estimator.hpp)
// that no published frame carries, one column each, named by their field
// (a matrix K by field_RC, R and C from 1): the replay CSV's last columns.
#define BETAMU_CSV_NAME_F(field, init, doc) "," #field
#define BETAMU_CSV_NAME_P(field, init, doc)
#define BETAMU_CSV_NAME_B(field, doc) "," #field
#define BETAMU_CSV_NAME_K(field, doc) "," #field "_11," #field "_12," #field "_21," #field "_22"

std::string diagnostic_columns() {
  return BETAMU_ESTIMATOR_DIAGNOSTICS(BETAMU_CSV_NAME_F, BETAMU_CSV_NAME_P, BETAMU_CSV_NAME_B,
                                      BETAMU_CSV_NAME_K);
}

std::string diagnostic_values(const core::EstimatorOutputs& o) {
  std::string s;
  char buf[32];
  auto add_float = [&](float x) {
    std::snprintf(buf, sizeof buf, ",%.7g", static_cast<double>(x));
    s += buf;
  };
#define BETAMU_CSV_VALUE_F(field, init, doc) add_float(o.field);
#define BETAMU_CSV_VALUE_P(field, init, doc)
#define BETAMU_CSV_VALUE_B(field, doc) s += o.field ? ",1" : ",0";
#define BETAMU_CSV_VALUE_K(field, doc) \
  add_float(o.field[0][0]);            \
  add_float(o.field[0][1]);            \
  add_float(o.field[1][0]);            \
  add_float(o.field[1][1]);
  BETAMU_ESTIMATOR_DIAGNOSTICS(BETAMU_CSV_VALUE_F, BETAMU_CSV_VALUE_P, BETAMU_CSV_VALUE_B,
                               BETAMU_CSV_VALUE_K)
  return s;
}
}  // namespace

std::string csv_header() {
  return "t,beta,beta_linear,mu,v,yaw_rate_est,alpha_f,alpha_r,beta_valid,mu_identified,degraded,"
         "tire_saturation,fault_code,beta_linear_valid,mu_confidence,numeric_guard,"
         "yaw_rate_meas,lat_accel_meas,long_accel_meas,road_wheel_angle,yaw_moment,"
         "imu_age,steering_age,cornering_scale,mu_model,mu_lower_bound,mu_uncertainty,"
         "lower_bound_valid,mu_from_longitudinal,mu_from_lateral,mu_held,active_codes" +
         diagnostic_columns();
}

std::string csv_row(const ReplayTick& tick) {
  const task::TickReport& r = tick.report;
  const core::EstimatorOutputs& o = r.outputs;
  const core::EstimatorInputs& in = r.inputs;
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "%s,%.7g,%.7g,%.6g,%.6g,%.7g,%.7g,%.7g,%d,%d,%d,%d,%u,%d,%.4g,%d,%.6g,%.6g,%.6g,%.7g,%.6g",
      format_time_s(tick.time_us).c_str(), static_cast<double>(o.beta_rad),
      static_cast<double>(r.beta_linear_rad), static_cast<double>(o.mu),
      static_cast<double>(o.speed_mps), static_cast<double>(o.yaw_rate_est_radps),
      static_cast<double>(o.alpha_front_rad), static_cast<double>(o.alpha_rear_rad),
      r.beta_mu.status.flags.beta_valid ? 1 : 0, r.beta_mu.status.flags.mu_identified ? 1 : 0,
      r.beta_mu.status.flags.degraded ? 1 : 0, r.beta_mu.status.flags.tire_saturation ? 1 : 0,
      static_cast<unsigned>(r.observer_state.fault_code),
      r.beta_linear_valid ? 1 : 0, static_cast<double>(o.mu_confidence),
      r.conditions.numeric_guard ? 1 : 0, static_cast<double>(in.yaw_rate_radps),
      static_cast<double>(in.lat_accel_mps2), static_cast<double>(in.long_accel_mps2),
      static_cast<double>(in.road_wheel_angle_rad), static_cast<double>(o.yaw_moment_nm));
  std::string s = buf;
  // Ages of the IMU and STEERING frames in s, empty before the first one.
  for (protocol::RxMsg m : {protocol::RxMsg::Imu, protocol::RxMsg::Steering}) {
    const auto i = static_cast<std::uint32_t>(m);
    s += ',';
    if (r.frame_seen[i]) s += format_time_s(r.frame_age_us[i]);
  }
  // The observer's own tire-law mu beside RoadFriction, then FRICTION_DETAIL
  // (values as the estimator computed them, bits as published).
  const protocol::FrictionDetailSignals& fd = r.friction_detail;
  char tail[160];
  std::snprintf(tail, sizeof tail, ",%.5g,%.6g,%.6g,%.6g,%d,%d,%d,%d,%u",
                static_cast<double>(o.cornering_scale), static_cast<double>(o.mu_model),
                static_cast<double>(o.mu_lower_bound), static_cast<double>(o.mu_uncertainty),
                fd.status.flags.lower_bound_valid ? 1 : 0, fd.status.flags.mu_from_longitudinal ? 1 : 0,
                fd.status.flags.mu_from_lateral ? 1 : 0, fd.status.flags.mu_held ? 1 : 0,
                static_cast<unsigned>(r.decision.active_codes));
  s += tail;
  s += diagnostic_values(o);
  return s;
}

}  // namespace betamu::replay
