#include "fault_harness.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "betamu/config/loader.hpp"
#include "betamu/sim/can_output.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/simulator.hpp"
#include "betamu/task/control_task.hpp"

namespace fault {

namespace protocol = betamu::protocol;
using betamu::hal::CanFrame;
using betamu::hal::TimedCanFrame;

namespace {

// Fault times are simulation times; the frames carry the log clock
// (betamu::sim::kEpochUs at simulation time 0).
std::uint64_t us(double t_s) {
  return betamu::sim::kEpochUs + static_cast<std::uint64_t>(std::llround(t_s * 1e6));
}
double sec(std::uint64_t t_us) {
  return t_us >= betamu::sim::kEpochUs ? static_cast<double>(t_us - betamu::sim::kEpochUs) * 1e-6 : 0.0;
}
double dur(std::uint64_t d_us) { return static_cast<double>(d_us) * 1e-6; }
bool in(const TimedCanFrame& f, std::uint64_t a, std::uint64_t b) { return f.time_us >= a && f.time_us < b; }

void set_counter(CanFrame& f, std::uint8_t c) {
  f.data[6] = static_cast<std::uint8_t>((f.data[6] & 0xF0u) | (c & 0x0Fu));
  f.data[7] = protocol::frame_crc(f.id, f.data);
}

class VecSource : public betamu::task::FrameSource {
 public:
  explicit VecSource(const Frames& f) : f_(f) {}
  std::uint64_t limit_us = 0;
  std::int64_t shift_us = 0;  ///< added to the receive time of every frame handed over
  bool next(TimedCanFrame& out) override {
    if (pos_ >= f_.size() || f_[pos_].time_us > limit_us) return false;
    out = f_[pos_++];
    const std::int64_t t = static_cast<std::int64_t>(out.time_us) + shift_us;
    out.time_us = t > 0 ? static_cast<std::uint64_t>(t) : 0u;
    return true;
  }

 private:
  const Frames& f_;
  std::size_t pos_ = 0;
};

class NullSink : public betamu::task::FrameSink {
 public:
  bool send(const CanFrame&) override { return true; }
};

class ZeroClock : public betamu::task::ExecClock {
 public:
  std::uint64_t now_us() const override { return 0; }
};

void sort_frames(Frames& f) {
  std::stable_sort(f.begin(), f.end(),
                   [](const TimedCanFrame& a, const TimedCanFrame& b) { return a.time_us < b.time_us; });
}

}  // namespace

bool make_base(const std::string& name, bool ground_speed, Base& out, std::string& error) {
  if (!betamu::config::load_vehicle_file(
          std::string(BETAMU_SOURCE_DIR) + "/config/vehicles/compact-4wm-ev.toml", out.p, error)) {
    return false;
  }
  betamu::sim::Scenario sc;
  if (!betamu::sim::load_scenario(name, sc, error)) return false;
  if (ground_speed) {
    sc.sensors.ground_speed = true;
    out.p.inputs.ground_speed = true;
  }
  betamu::sim::SimOptions so;
  so.seed = 1;
  betamu::sim::SimResult r;
  if (!betamu::sim::simulate(sc, out.p, so, r, error)) return false;
  out.frames = betamu::sim::to_timed_frames(r.messages);
  sort_frames(out.frames);
  out.ref = run(out.p, out.frames);
  return true;
}

std::vector<TickRow> run(const betamu::Params& p, const Frames& frames, const TimeJump* jump) {
  std::vector<TickRow> rows;
  if (frames.empty()) return rows;
  auto task = std::make_unique<betamu::task::ControlTask>();
  task->init(p);
  VecSource src(frames);
  NullSink sink;
  ZeroClock clock;
  const std::uint64_t period = betamu::period_us(p);
  const std::uint64_t t0 = frames.front().time_us;
  const std::uint64_t n = (frames.back().time_us - t0) / period + 1;
  rows.reserve(n);
  for (std::uint64_t k = 0; k < n; ++k) {
    std::uint64_t t = t0 + k * period;
    if (jump != nullptr && k >= jump->at) {
      // The clock jumps: the ticks and the receive times of the frames that
      // arrive from then on.
      const std::int64_t s = static_cast<std::int64_t>(t) + jump->shift_us;
      t = s > 0 ? static_cast<std::uint64_t>(s) : 0u;
      src.shift_us = jump->shift_us;
    }
    src.limit_us = t0 + k * period;  // which frames have arrived (the bus's own time)
    task->tick(t, src, sink, &clock);
    const betamu::task::TickReport& rep = task->last();
    TickRow row;
    row.t_us = t0 + k * period;
    row.beta_rad = rep.beta_mu.body_slip_angle_rad;
    row.speed_mps = rep.beta_mu.vehicle_speed_mps;
    row.beta_valid = rep.beta_mu.status.flags.beta_valid;
    row.degraded = rep.beta_mu.status.flags.degraded;
    row.code = rep.observer_state.fault_code;
    row.active = rep.decision.active_codes;
    row.excluded = rep.outputs.excluded_inputs;
    row.mu_model = rep.outputs.mu_model;
    rows.push_back(row);
  }
  return rows;
}

void modify_imu(Frames& f, double t0, double t1, const ImuFn& fn) {
  for (TimedCanFrame& x : f) {
    if (x.frame.id != protocol::kIdImu || !in(x, us(t0), us(t1))) continue;
    protocol::ImuSignals s;
    if (!protocol::unpack_imu(x.frame, s)) continue;
    fn(s, sec(x.time_us));
    protocol::pack_imu(s, protocol::frame_counter(x.frame), x.frame);
  }
}

void modify_steering(Frames& f, double t0, double t1, const SteerFn& fn) {
  for (TimedCanFrame& x : f) {
    if (x.frame.id != protocol::kIdSteering || !in(x, us(t0), us(t1))) continue;
    protocol::SteeringSignals s;
    if (!protocol::unpack_steering(x.frame, s)) continue;
    fn(s, sec(x.time_us));
    protocol::pack_steering(s, protocol::frame_counter(x.frame), x.frame);
  }
}

void modify_wheels(Frames& f, std::uint32_t id, double t0, double t1, const WheelFn& fn) {
  for (TimedCanFrame& x : f) {
    if (x.frame.id != id || !in(x, us(t0), us(t1))) continue;
    protocol::WheelSpeedSignals s;
    if (!protocol::unpack_wheel_speed(x.frame, s)) continue;
    fn(s, sec(x.time_us));
    protocol::pack_wheel_speed(id, s, protocol::frame_counter(x.frame), x.frame);
  }
}

void modify_ground(Frames& f, double t0, double t1, const GroundFn& fn) {
  for (TimedCanFrame& x : f) {
    if (x.frame.id != protocol::kIdGroundSpeed || !in(x, us(t0), us(t1))) continue;
    protocol::GroundSpeedSignals s;
    if (!protocol::unpack_ground_speed(x.frame, s)) continue;
    fn(s, sec(x.time_us));
    protocol::pack_ground_speed(s, protocol::frame_counter(x.frame), x.frame);
  }
}

void freeze(Frames& f, std::uint32_t id, double t0, double t1) {
  CanFrame last;
  bool have = false;
  for (TimedCanFrame& x : f) {
    if (x.frame.id != id) continue;
    if (x.time_us < us(t0)) {
      last = x.frame;
      have = true;
    } else if (in(x, us(t0), us(t1)) && have) {
      x.frame = last;
    }
  }
}

void drop(Frames& f, std::uint32_t id, double t0, double t1) {
  f.erase(std::remove_if(f.begin(), f.end(),
                         [&](const TimedCanFrame& x) { return x.frame.id == id && in(x, us(t0), us(t1)); }),
          f.end());
}

void reboot(Frames& f, std::uint32_t id, double t0, double zero_s) {
  std::uint8_t c = 0;
  for (TimedCanFrame& x : f) {
    if (x.frame.id != id || x.time_us < us(t0)) continue;
    c = protocol::next_counter(c);
    if (x.time_us < us(t0 + zero_s)) {
      for (int b = 0; b < 6; ++b) x.frame.data[b] = 0;  // every value 0 (bytes 0..5)
    }
    set_counter(x.frame, c);
  }
}

void duplicate(Frames& f, std::uint32_t id, double t0, double t1) {
  Frames out;
  out.reserve(f.size() * 2);
  for (const TimedCanFrame& x : f) {
    out.push_back(x);
    if (x.frame.id == id && in(x, us(t0), us(t1))) {
      TimedCanFrame d = x;
      d.time_us += 100;  // the copy 0.1 ms later
      out.push_back(d);
    }
  }
  f = out;
  sort_frames(f);
}

void reorder(Frames& f, std::uint32_t id, double t0, double t1) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < f.size(); ++i) {
    if (f[i].frame.id == id && in(f[i], us(t0), us(t1))) idx.push_back(i);
  }
  for (std::size_t k = 0; k + 1 < idx.size(); k += 2) {
    std::swap(f[idx[k]].frame, f[idx[k + 1]].frame);  // times kept: the later frame arrives first
  }
}

void bad_crc(Frames& f, std::uint32_t id, double t0, double t1) {
  for (TimedCanFrame& x : f) {
    if (x.frame.id == id && in(x, us(t0), us(t1))) x.frame.data[7] ^= 0x5Au;
  }
}

void bad_dlc(Frames& f, std::uint32_t id, double t0, double t1) {
  for (TimedCanFrame& x : f) {
    if (x.frame.id == id && in(x, us(t0), us(t1))) x.frame.len = 7;
  }
}

void stuck_counter(Frames& f, std::uint32_t id, double t0, double t1) {
  std::uint8_t c = 0;
  bool have = false;
  for (TimedCanFrame& x : f) {
    if (x.frame.id != id) continue;
    if (x.time_us < us(t0)) {
      c = protocol::frame_counter(x.frame);
      have = true;
    } else if (in(x, us(t0), us(t1)) && have) {
      set_counter(x.frame, c);
    }
  }
}

void flood(Frames& f, double t0, double t1, unsigned n, std::uint32_t seed) {
  static const std::uint32_t kIds[] = {protocol::kIdImu, protocol::kIdSteering,
                                       protocol::kIdWheelSpeedFront, protocol::kIdWheelSpeedRear,
                                       protocol::kIdMotorCurrentFront, protocol::kIdMotorCurrentRear,
                                       protocol::kIdGroundSpeed};
  std::uint32_t s = seed ? seed : 1u;
  auto rnd = [&s]() {
    s ^= s << 13;
    s ^= s >> 17;
    s ^= s << 5;
    return s;
  };
  const std::uint64_t a = us(t0), b = us(t1);
  for (unsigned i = 0; i < n; ++i) {
    TimedCanFrame x;
    x.time_us = a + rnd() % (b > a ? b - a : 1u);
    x.frame.id = kIds[rnd() % 7u];
    x.frame.len = 8;
    for (int k = 0; k < 7; ++k) x.frame.data[k] = static_cast<std::uint8_t>(rnd());
    x.frame.data[7] = protocol::frame_crc(x.frame.id, x.frame.data);
    f.push_back(x);
  }
  sort_frames(f);
}

Score score(const std::vector<TickRow>& ref, const std::vector<TickRow>& r, double t0, double t1) {
  Score s;
  const double kDeg = 180.0 / 3.14159265358979;
  const std::size_t n = std::min(ref.size(), r.size());
  const std::uint64_t a = us(t0), b = us(t1), c = us(t1 + 1.0);
  std::uint64_t last_abnormal = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const TickRow& x = r[i];
    const TickRow& y = ref[i];
    const double db = std::fabs(static_cast<double>(x.beta_rad - y.beta_rad)) * kDeg;
    const double dv = std::fabs(static_cast<double>(x.speed_mps - y.speed_mps));
    const bool off1 = db > 1.0 || dv > 0.1 * std::fabs(static_cast<double>(y.speed_mps)) + 0.5;
    if (x.beta_valid && !x.degraded && x.code == 0 && off1) {
      ++s.silent_bad_ticks;
      if (x.t_us >= b + 20000u) ++s.silent_after_ticks;
    }
    if (x.t_us <= b + 100000u) {
      s.mu_after = x.mu_model;
      s.mu_after_ref = y.mu_model;
    }
    if (x.beta_valid && db > 2.0) ++s.valid_bad2_ticks;
    if (x.beta_valid) s.max_beta_err_valid_deg = std::max(s.max_beta_err_valid_deg, db);
    const bool flagged = x.degraded || x.code != 0 || (!x.beta_valid && y.beta_valid);
    if (x.t_us >= a && s.detect_s < 0.0 && flagged) s.detect_s = dur(x.t_us - a);
    if (x.t_us >= a && x.t_us <= c) {
      s.codes = static_cast<std::uint16_t>(s.codes | x.active);
      s.excluded = static_cast<std::uint16_t>(s.excluded | x.excluded);
    }
    const bool abnormal = x.degraded != y.degraded || x.code != y.code || x.beta_valid != y.beta_valid ||
                          (x.beta_valid && off1);
    if (x.t_us >= b && abnormal) last_abnormal = x.t_us;
  }
  s.recover_s = last_abnormal > b ? dur(last_abnormal - b) : 0.0;
  return s;
}

std::string codes_text(std::uint16_t codes) {
  std::string t;
  for (unsigned k = 1; k < 16; ++k) {
    if ((codes & (1u << k)) != 0u) {
      if (!t.empty()) t += ",";
      t += std::to_string(k);
    }
  }
  return t.empty() ? "-" : t;
}

}  // namespace fault
