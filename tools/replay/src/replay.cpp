#include "betamu/replay/replay.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <map>
#include <memory>
#include <numeric>

#include "betamu/core/estimator.hpp"

namespace betamu::replay {

namespace {

/// Frames of the sorted log up to the current tick's time.
class LogSource : public task::FrameSource {
 public:
  LogSource(const std::vector<canlog::LogRecord>& recs, const std::vector<std::size_t>& order)
      : recs_(recs), order_(order) {}
  std::uint64_t limit_us = 0;
  std::uint64_t skipped_fd = 0;
  std::uint64_t skipped_error = 0;
  std::uint64_t delivered = 0;
  std::map<std::uint32_t, std::uint64_t> unknown;  ///< unknown identifiers -> frames

  bool next(hal::TimedCanFrame& out) override {
    while (pos_ < order_.size()) {
      const canlog::LogRecord& r = recs_[order_[pos_]];
      if (r.time_us > limit_us) return false;
      ++pos_;
      if (r.error_frame) {
        ++skipped_error;
        continue;
      }
      if (r.frame.fd) {
        ++skipped_fd;
        continue;
      }
      out.time_us = r.time_us;
      out.frame = r.frame;
      ++delivered;
      if (r.frame.extended || r.frame.remote ||
          protocol::rx_msg_of(r.frame.id) == protocol::RxMsg::Count) {
        ++unknown[r.frame.id | (r.frame.extended ? 0x80000000u : 0u)];
      }
      return true;
    }
    return false;
  }

 private:
  const std::vector<canlog::LogRecord>& recs_;
  const std::vector<std::size_t>& order_;
  std::size_t pos_ = 0;
};

class CollectSink : public task::FrameSink {
 public:
  std::vector<hal::CanFrame> frames;
  bool send(const hal::CanFrame& f) override {
    frames.push_back(f);
    return true;
  }
};

/// The virtual clock: execution takes no time, so replay is deterministic.
class VirtualClock : public task::ExecClock {
 public:
  std::uint64_t now = 0;
  std::uint64_t now_us() const override { return now; }
};

}  // namespace

bool run_replay(const std::vector<canlog::LogRecord>& records, const ReplayOptions& options,
                ReplayResult& out, std::string& error) {
  out = ReplayResult{};
  if (records.empty()) {
    error = "no CAN frames in the log";
    return false;
  }
  std::vector<std::size_t> order(records.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&records](std::size_t a, std::size_t b) {
    return records[a].time_us < records[b].time_us;
  });
  const std::uint64_t t_last = records[order.back()].time_us;
  const std::string iface = records[order.front()].iface;
  const std::uint64_t period = period_us(options.params);
  if (period == 0) {
    error = "control period is 0";
    return false;
  }

  // Segments between gaps of more than kRestartGapUs: [first, last] frame
  // times. Each has its own tick grid from its first frame.
  struct Segment {
    std::uint64_t first_us, last_us;
  };
  std::vector<Segment> segments;
  segments.push_back(Segment{records[order.front()].time_us, records[order.front()].time_us});
  for (std::size_t i = 1; i < order.size(); ++i) {
    const std::uint64_t t = records[order[i]].time_us;
    if (t - segments.back().last_us > kRestartGapUs) {
      out.gaps.push_back(ReplayGap{segments.back().last_us, t});
      segments.push_back(Segment{t, t});
    } else {
      segments.back().last_us = t;
    }
  }
  // Each segment spans at most (its frames - 1) * kRestartGapUs, so the
  // ticks (and this reservation) are bounded by the log's size.
  std::uint64_t n_ticks = 0;
  for (const Segment& seg : segments) n_ticks += (seg.last_us - seg.first_us) / period + 1;

  // The estimators are large: keep them off the stack.
  auto task = std::make_unique<task::ControlTask>();
  auto linear = std::make_unique<core::Estimator>();
  task->init(options.params, options.linear_baseline ? linear.get() : nullptr);

  LogSource src(records, order);
  CollectSink sink;
  VirtualClock clock;
  out.ticks.reserve(n_ticks);
  out.sent.reserve(task::kTxFramesPerTick * n_ticks);
  for (std::size_t s = 0; s < segments.size(); ++s) {
    const Segment& seg = segments[s];
    if (s > 0) task->note_outage(out.ticks.back().time_us);
    const std::uint64_t n = (seg.last_us - seg.first_us) / period + 1;
    for (std::uint64_t k = 0; k < n; ++k) {
      const std::uint64_t t = seg.first_us + k * period;
      src.limit_us = t;
      clock.now = t;
      sink.frames.clear();
      task->tick(t, src, sink, &clock);
      ReplayTick rt;
      rt.time_us = t;
      rt.report = task->last();
      out.ticks.push_back(rt);
      for (const hal::CanFrame& f : sink.frames) {
        canlog::LogRecord r;
        r.time_us = t;
        r.iface = iface;
        r.frame = f;
        out.sent.push_back(r);
      }
    }
  }
  // Frames after the last tick (none: the last tick is at or before the last
  // frame, and frames at exactly the last tick's time were delivered) are
  // still counted when skipped.
  src.limit_us = t_last;
  hal::TimedCanFrame rest;
  while (src.next(rest)) {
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
  return true;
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
         "lower_bound_valid,mu_from_longitudinal,mu_from_lateral,mu_held" +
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
      r.beta_mu.beta_valid ? 1 : 0, r.beta_mu.mu_identified ? 1 : 0, r.beta_mu.degraded ? 1 : 0,
      r.beta_mu.tire_saturation ? 1 : 0, static_cast<unsigned>(r.observer_state.fault_code),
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
  std::snprintf(tail, sizeof tail, ",%.5g,%.6g,%.6g,%.6g,%d,%d,%d,%d",
                static_cast<double>(o.cornering_scale), static_cast<double>(o.mu_model),
                static_cast<double>(o.mu_lower_bound), static_cast<double>(o.mu_uncertainty),
                fd.lower_bound_valid ? 1 : 0, fd.mu_from_longitudinal ? 1 : 0,
                fd.mu_from_lateral ? 1 : 0, fd.mu_held ? 1 : 0);
  s += tail;
  s += diagnostic_values(o);
  return s;
}

}  // namespace betamu::replay
