#include "betamu/replay/replay.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

namespace {

/// The spool's buffer, bytes: one write(2) or read(2) per this many (about
/// 40 000 records of 8 bytes), a small share of the replay's memory.
constexpr std::size_t kSpoolBuffer = 1u << 20;
/// One record in the spool: time_us (8 bytes), id (4), len,
/// bits (extended 1, remote 2, fd 4, error frame 8, an interface name
/// follows 16), FD flags, direction; then the name's length and bytes when
/// bit 16 is set (a record whose interface differs from the record before;
/// before the first, the name is empty), then the data: a classic frame's 8
/// bytes (len of them count; the rest as the source had them), an FD frame's len.
constexpr std::size_t kSpoolHeader = 8u + 4u + 4u;
/// The most one record takes: header, a name's length byte and up to 255
/// bytes of name, 64 data bytes.
constexpr std::size_t kSpoolMaxRecord = kSpoolHeader + 1u + 255u + 64u;

/// Fixed-size copies in the machine's byte order (the file is read back by
/// the same process): one load or store each.
template <typename T>
void put_raw(char* p, T v) {
  std::memcpy(p, &v, sizeof v);
}
template <typename T>
T get_raw(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

SpooledSource::SpooledSource(canlog::RecordSource& in) : in_(in) {
  const char* dir = std::getenv("TMPDIR");
  std::string tmpl = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/betamu-spool-XXXXXX";
  fd_ = ::mkstemp(tmpl.data());
  if (fd_ < 0) {
    mode_ = Mode::Pass;  // no temporary file: the log is read twice
    return;
  }
  ::unlink(tmpl.c_str());
  buf_.resize(kSpoolBuffer);
}

SpooledSource::~SpooledSource() {
  if (fd_ >= 0) ::close(fd_);
}

void SpooledSource::stop_spooling() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  mode_ = Mode::Pass;
  buf_.clear();
  buf_.shrink_to_fit();
}

bool SpooledSource::flush() {
  std::size_t done = 0;
  while (done < len_) {
    const ssize_t w = ::write(fd_, buf_.data() + done, len_ - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    done += static_cast<std::size_t>(w);
  }
  len_ = 0;
  return true;
}

bool SpooledSource::put(const canlog::RecordView& r) {
  if (len_ + kSpoolMaxRecord > buf_.size() && !flush()) return false;
  const hal::CanFrame& f = r.frame;
  const std::size_t name_len = r.iface.size();
  // The interface as the record before's (nearly always): compared in line,
  // a name is a few characters.
  bool new_iface = name_len != iface_.size();
  for (std::size_t k = 0; k < name_len && !new_iface; ++k) new_iface = r.iface[k] != iface_[k];
  if (new_iface && name_len > 255u) return false;  // not kept: the log is read again
  const std::uint32_t n = f.len <= 64u ? f.len : 64u;
  char* p = buf_.data() + len_;
  put_raw(p, r.time_us);
  put_raw(p + 8, f.id);
  p[12] = static_cast<char>(n);
  p[13] = static_cast<char>((f.extended ? 1 : 0) | (f.remote ? 2 : 0) | (f.fd ? 4 : 0) |
                            (r.error_frame ? 8 : 0) | (new_iface ? 16 : 0));
  p[14] = static_cast<char>(f.flags);
  p[15] = r.direction;
  p += kSpoolHeader;
  if (new_iface) {
    *p++ = static_cast<char>(name_len);
    std::memcpy(p, r.iface.data(), name_len);
    p += name_len;
    iface_.assign(r.iface.data(), name_len);
  }
  // A classic frame's 8 bytes whatever its length (one fixed copy each way),
  // an FD frame's len.
  const std::uint32_t stored = n <= 8u ? 8u : n;
  if (n <= 8u) {
    std::memcpy(p, f.data, 8);
  } else {
    std::memcpy(p, f.data, n);
  }
  p += stored;
  len_ = static_cast<std::size_t>(p - buf_.data());
  return true;
}

bool SpooledSource::refill(std::size_t need) {
  // Moves what is left to the front and reads until need bytes are there
  // or the file ends.
  if (pos_ > 0) {
    std::memmove(buf_.data(), buf_.data() + pos_, len_ - pos_);
    len_ -= pos_;
    pos_ = 0;
  }
  while (len_ < need && !file_eof_) {
    const ssize_t n = ::read(fd_, buf_.data() + len_, buf_.size() - len_);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error_ = std::string("temporary copy of the records: read error: ") + std::strerror(errno);
      return false;
    }
    if (n == 0) file_eof_ = true;
    len_ += static_cast<std::size_t>(n);
  }
  return len_ >= need;
}

bool SpooledSource::next(canlog::RecordView& out) {
  if (mode_ == Mode::Pass) return in_.next(out);
  if (mode_ == Mode::Record) {
    if (!in_.next(out)) {
      at_end_ = in_.error().empty();
      return false;
    }
    if (!put(out)) stop_spooling();
    return true;
  }
  // Replay.
  if (!error_.empty()) return false;
  if (len_ - pos_ < kSpoolMaxRecord && !file_eof_) {
    if (!refill(kSpoolMaxRecord) && !error_.empty()) return false;
  }
  if (len_ == pos_) return false;  // the end
  const std::size_t have = len_ - pos_;
  const char* p = buf_.data() + pos_;
  if (have < kSpoolHeader) {
    error_ = "temporary copy of the records: truncated";
    return false;
  }
  const auto n = static_cast<std::uint32_t>(static_cast<unsigned char>(p[12]));
  const auto bits = static_cast<unsigned>(static_cast<unsigned char>(p[13]));
  std::size_t used = kSpoolHeader;
  if ((bits & 16u) != 0u) {
    if (have < used + 1u || have < used + 1u + static_cast<unsigned char>(p[used])) {
      error_ = "temporary copy of the records: truncated";
      return false;
    }
    const std::size_t name_len = static_cast<unsigned char>(p[used]);
    iface_.assign(p + used + 1u, name_len);
    used += 1u + name_len;
  }
  const std::uint32_t stored = n <= 8u ? 8u : n;
  if (n > 64u || have < used + stored) {
    error_ = "temporary copy of the records: truncated";
    return false;
  }
  hal::CanFrame& f = out.frame;
  f.id = get_raw<std::uint32_t>(p + 8);
  f.len = static_cast<std::uint8_t>(n);
  f.extended = (bits & 1u) != 0u;
  f.remote = (bits & 2u) != 0u;
  f.fd = (bits & 4u) != 0u;
  f.flags = static_cast<std::uint8_t>(p[14]);
  if (n <= 8u) {
    std::memcpy(f.data, p + used, 8);
    for (std::uint32_t k = 8; k < sizeof f.data; ++k) f.data[k] = 0;
  } else {
    for (std::uint8_t& b : f.data) b = 0;
    std::memcpy(f.data, p + used, n);
  }
  out.time_us = get_raw<std::uint64_t>(p);
  out.error_frame = (bits & 8u) != 0u;
  out.direction = p[15];
  out.iface = iface_;
  pos_ += used + stored;
  return true;
}

bool SpooledSource::rewind() {
  if (mode_ == Mode::Record && at_end_ && flush() && ::lseek(fd_, 0, SEEK_SET) == 0) {
    mode_ = Mode::Replay;
    pos_ = len_ = 0;
    file_eof_ = false;
    iface_.clear();
    error_.clear();
    return true;
  }
  if (mode_ == Mode::Replay) {
    if (::lseek(fd_, 0, SEEK_SET) != 0) {
      error_ = std::string("temporary copy of the records: cannot rewind: ") + std::strerror(errno);
      return false;
    }
    pos_ = len_ = 0;
    file_eof_ = false;
    iface_.clear();
    error_.clear();
    return true;
  }
  // Not a whole first pass, or the file failed: read the input again.
  stop_spooling();
  return in_.rewind();
}

const std::string& SpooledSource::error() const {
  return mode_ == Mode::Replay ? error_ : in_.error();
}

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
      if (rt.report.beta_mu.beta_valid) ++out.beta_valid_ticks;
      if (rt.report.beta_mu.mu_identified) ++out.mu_identified_ticks;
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
  std::snprintf(tail, sizeof tail, ",%.5g,%.6g,%.6g,%.6g,%d,%d,%d,%d,%u",
                static_cast<double>(o.cornering_scale), static_cast<double>(o.mu_model),
                static_cast<double>(o.mu_lower_bound), static_cast<double>(o.mu_uncertainty),
                fd.lower_bound_valid ? 1 : 0, fd.mu_from_longitudinal ? 1 : 0,
                fd.mu_from_lateral ? 1 : 0, fd.mu_held ? 1 : 0,
                static_cast<unsigned>(r.decision.active_codes));
  s += tail;
  s += diagnostic_values(o);
  return s;
}

}  // namespace betamu::replay
