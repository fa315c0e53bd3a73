// Simulation loop: driver and road inputs, RK4 integration of the truth model,
// sensor sampling on each sender's own jittered 10 ms schedule, faults.
#include "betamu/sim/simulator.hpp"

#include <algorithm>
#include <cmath>

#include "betamu/sim/rng.hpp"

namespace betamu::sim {

std::size_t frame_signals(SensorFrame f, std::array<Signal, 3>& out) {
  switch (f) {
    case SensorFrame::Imu:
      out = {Signal::YawRate, Signal::LatAccel, Signal::LongAccel};
      return 3;
    case SensorFrame::Steering:
      out = {Signal::SteeringAngle, Signal::SteeringRate, Signal::SteeringRate};
      return 2;
    case SensorFrame::WheelSpeedFront:
      out = {Signal::WheelSpeedFL, Signal::WheelSpeedFR, Signal::WheelSpeedFR};
      return 2;
    case SensorFrame::WheelSpeedRear:
      out = {Signal::WheelSpeedRL, Signal::WheelSpeedRR, Signal::WheelSpeedRR};
      return 2;
    case SensorFrame::MotorCurrentFront:
      out = {Signal::MotorCurrentFL, Signal::MotorCurrentFR, Signal::MotorCurrentFR};
      return 2;
    case SensorFrame::MotorCurrentRear:
      out = {Signal::MotorCurrentRL, Signal::MotorCurrentRR, Signal::MotorCurrentRR};
      return 2;
    case SensorFrame::GroundSpeed:
    case SensorFrame::Count:
      break;
  }
  out = {Signal::GroundSpeed, Signal::GroundSpeed, Signal::GroundSpeed};
  return 1;
}

namespace {

constexpr std::uint64_t kSendPeriodUs = 10000;

/// The true value of every signal at one instant (interpolated between steps).
using SignalValues = std::array<double, kSignalCount>;

SignalValues lerp(const SignalValues& a, const SignalValues& b, double w) {
  SignalValues out{};
  for (std::size_t i = 0; i < kSignalCount; ++i) out[i] = a[i] + w * (b[i] - a[i]);
  return out;
}

struct Driver {
  const Scenario& sc;
  const TruthVehicle& v;
  double integral = 0.0;  ///< speed-controller integral of the error, m

  double steering_wheel_angle(double t) const {
    const double a = sc.steering_rad.value(t);
    return sc.steering_road_wheel ? a * v.steering_ratio : a;
  }
  double steering_wheel_rate(double t) const {
    const double a = sc.steering_rad.rate(t);
    return sc.steering_road_wheel ? a * v.steering_ratio : a;
  }
  double road_mu(double t, double dist, double offset_m) const {
    return sc.road.distance_basis ? sc.road.mu_at(dist + offset_m) : sc.road.mu_at(t);
  }

  /// Inputs at time t for state x; advances the controller by dt when step is true.
  Inputs inputs(double t, const State& x, double dt, bool step) {
    Inputs in;
    in.road_wheel_angle_rad = steering_wheel_angle(t) / v.steering_ratio;
    in.bank_rad = sc.road.bank_rad;
    in.grade_rad = sc.road.grade_rad;
    const double px[kWheels] = {v.lf_m, v.lf_m, -v.lr_m, -v.lr_m};
    for (std::size_t i = 0; i < kWheels; ++i) in.mu_road[i] = road_mu(t, x[kDist], px[i]);
    const DriveConfig& d = sc.drive;
    const double rw = v.wheel_radius_m;
    std::array<double, kWheels> torque{};
    bool saturated = false;
    double err = 0.0;
    if (d.mode == DriveMode::Speed) {
      const double vt = d.speed_mps.value(t);
      const double at = d.speed_mps.rate(t);
      err = vt - x[kVx];
      const double vx = x[kVx];
      const double resist = v.chassis.rolling_resistance * v.mass_kg * kGravity * std::tanh(vx / 0.3) +
                            0.5 * v.chassis.air_density_kgpm3 * v.chassis.drag_area_m2 * vx *
                                std::fabs(vx);
      // The driver knows the grade: gravity's component along the path is fed forward.
      const double climb = sc.road.grade_rad != 0.0 ? -v.mass_kg * road_gravity(0.0, sc.road.grade_rad).gx : 0.0;
      const double force = climb + v.effective_mass_kg() * at +
                           v.mass_kg * (d.kp_per_s * err + d.ki_per_s2 * integral) + resist;
      const double total = force * rw;
      torque[FL] = torque[FR] = 0.5 * total * d.front_share;
      torque[RL] = torque[RR] = 0.5 * total * (1.0 - d.front_share);
    } else {
      const double all = d.torque_all_nm.value(t);
      const double f = d.torque_front_nm.value(t);
      const double r = d.torque_rear_nm.value(t);
      torque[FL] = torque[FR] = all + f;
      torque[RL] = torque[RR] = all + r;
    }
    if (!sc.yaw_moment_nm.empty()) {
      const double dt_lr = sc.yaw_moment_nm.value(t) * rw / (v.track_front_m + v.track_rear_m);
      torque[FL] -= dt_lr;
      torque[RL] -= dt_lr;
      torque[FR] += dt_lr;
      torque[RR] += dt_lr;
    }
    for (std::size_t i = 0; i < kWheels; ++i) {
      const double lim = d.max_torque_nm;
      if (torque[i] > lim || torque[i] < -lim) saturated = true;
      in.torque_nm[i] = std::clamp(torque[i], -lim, lim);
    }
    if (step && d.mode == DriveMode::Speed) {
      // Conditional integration (anti-windup): hold the integral while a motor saturates
      // in the direction the error pushes.
      if (!saturated || (err * integral < 0.0)) integral += err * dt;
    }
    return in;
  }
};

struct Sender {
  bool enabled = false;
  std::uint64_t phase_us = 0;
  std::uint64_t index = 0;        ///< transmissions scheduled so far
  std::uint64_t next_time_us = 0; ///< the next transmission's time
  std::uint8_t next_counter = 0;
  std::uint8_t last_counter = 0;
  bool any_sent = false;
  bool any_accepted = false;        ///< a receiver has accepted a frame (mirror of the rule)
  std::uint8_t accepted_counter = 0;  ///< counter of the last frame a receiver accepted
  Rng jitter;
  std::array<std::uint32_t, 16> fault_count{};  ///< per fault index: transmissions inside its interval
};

}  // namespace

namespace {

/// The largest over all windows of at least window_s of the window's minimum of value(row).
template <typename Value>
double sustained_level(const std::vector<TruthRow>& truth, double window_s, Value value) {
  // Largest U with u >= U for window_s without a break = the largest over all
  // windows of the window's minimum. A monotonic deque over the rows, O(n).
  if (truth.size() < 2) return 0.0;
  const auto window_us = static_cast<std::uint64_t>(std::llround(window_s * 1e6));
  double best = 0.0;
  std::vector<std::size_t> dq;  // indices with increasing u
  std::size_t head = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    while (dq.size() > head && value(truth[dq.back()]) >= value(truth[i])) dq.pop_back();
    dq.push_back(i);
    // The shortest window ending at i that spans at least window_s.
    while (start + 1 <= i && truth[i].t_us - truth[start + 1].t_us >= window_us) ++start;
    while (dq[head] < start) ++head;
    if (truth[i].t_us - truth[start].t_us >= window_us) {
      best = std::max(best, value(truth[dq[head]]));
    }
    if (head > 4096) {  // compact
      dq.erase(dq.begin(), dq.begin() + static_cast<std::ptrdiff_t>(head));
      head = 0;
    }
  }
  return best;
}

}  // namespace

double sustained_utilisation(const std::vector<TruthRow>& truth, double window_s) {
  return sustained_level(truth, window_s, [](const TruthRow& r) { return r.u; });
}

double axle_peak_ratio(const TruthRow& row) {
  const double front = 0.5 * (row.peak_ratio[0] + row.peak_ratio[1]);
  const double rear = 0.5 * (row.peak_ratio[2] + row.peak_ratio[3]);
  return std::max(front, rear);
}

double sustained_peak_ratio(const std::vector<TruthRow>& truth, double window_s) {
  return sustained_level(truth, window_s, [](const TruthRow& r) { return axle_peak_ratio(r); });
}

bool simulate(const Scenario& sc, const Params& vehicle, const SimOptions& opt, SimResult& out,
              std::string& error) {
  out = SimResult{};
  TruthVehicle v;
  if (!make_truth(vehicle, sc, v, error)) return false;
  out.vehicle = v;
  if (opt.step_us == 0 || opt.step_us > kSendPeriodUs) {
    error = "simulate: integration step must be in 1..10000 us";
    return false;
  }
  if (sc.faults.size() > 16) {
    error = sc.path + ": faults: at most 16 faults";
    return false;
  }
  const double duration_s = opt.duration_s >= 0.0 ? std::min(opt.duration_s, sc.duration_s)
                                                  : sc.duration_s;
  const std::uint64_t duration_us =
      static_cast<std::uint64_t>(std::llround(duration_s * 1e6)) / opt.step_us * opt.step_us;
  const double dt = static_cast<double>(opt.step_us) * 1e-6;

  // Which frames the vehicle sends.
  std::array<bool, kFrameCount> sent{};
  sent[static_cast<std::size_t>(SensorFrame::Imu)] = true;
  sent[static_cast<std::size_t>(SensorFrame::Steering)] = true;
  const bool wheel = sc.sensors.wheel_speeds.value_or(vehicle.inputs.wheel_speeds);
  // A scenario's sensors.motor_currents sets both axles; else the vehicle's
  // inputs.motor_currents_front / _rear (default inputs.motor_currents).
  const bool current_front = sc.sensors.motor_currents.value_or(motor_currents_sent(vehicle.inputs, 0));
  const bool current_rear = sc.sensors.motor_currents.value_or(motor_currents_sent(vehicle.inputs, 1));
  const bool ground = sc.sensors.ground_speed.value_or(vehicle.inputs.ground_speed);
  sent[static_cast<std::size_t>(SensorFrame::WheelSpeedFront)] = wheel;
  sent[static_cast<std::size_t>(SensorFrame::WheelSpeedRear)] = wheel;
  sent[static_cast<std::size_t>(SensorFrame::MotorCurrentFront)] = current_front;
  sent[static_cast<std::size_t>(SensorFrame::MotorCurrentRear)] = current_rear;
  sent[static_cast<std::size_t>(SensorFrame::GroundSpeed)] = ground;
  out.sent = sent;

  // Random streams: one per purpose, so that changing one leaves the others alone.
  Rng phase_rng(stream_seed(opt.seed, 1));
  std::array<Sender, kFrameCount> senders;
  const auto jitter_us = static_cast<std::int64_t>(std::llround(sc.sensors.jitter_s * 1e6));
  for (std::size_t f = 0; f < kFrameCount; ++f) {
    Sender& s = senders[f];
    s.enabled = sent[f];
    // Drawn for every frame, used or not, so the streams do not depend on the inputs.
    const auto drawn = static_cast<std::uint64_t>(phase_rng.uniform_int(500, 9500));
    s.phase_us = sc.sensors.phase_s[f].has_value()
                     ? static_cast<std::uint64_t>(std::llround(*sc.sensors.phase_s[f] * 1e6))
                     : drawn;
    s.jitter.reseed(stream_seed(opt.seed, 100 + f));
    const std::int64_t j = s.jitter.uniform_int(-jitter_us, jitter_us);
    s.next_time_us = static_cast<std::uint64_t>(
        std::max<std::int64_t>(static_cast<std::int64_t>(s.phase_us) + j, 1));
  }
  std::array<Rng, kSignalCount> noise;
  for (std::size_t i = 0; i < kSignalCount; ++i) noise[i].reseed(stream_seed(opt.seed, 200 + i));

  // Initial state.
  State x = rolling_state(v, sc.initial_speed_mps);
  x[kVy] = sc.initial_lateral_speed_mps;
  x[kR] = sc.initial_yaw_rate_radps;
  if (std::fabs(sc.initial_speed_mps) > 0.1 && std::fabs(sc.initial_yaw_rate_radps) > 0.0) {
    x[kAyF] = sc.initial_speed_mps * sc.initial_yaw_rate_radps;
  }
  {
    // The lagged specific forces start where a steady state on the slope puts them.
    const RoadGravity g0 = road_gravity(sc.road.bank_rad, sc.road.grade_rad);
    if (g0.gy != 0.0) x[kAyF] -= g0.gy;
    if (g0.gx != 0.0) x[kAxF] -= g0.gx;
  }
  Driver driver{sc, v};

  auto signals_of = [&](double t, const State& s, const Inputs& in, const Outputs& o) {
    SignalValues sv{};
    sv[static_cast<std::size_t>(Signal::YawRate)] = s[kR];
    // The accelerometer reads specific force in body axes (= a_y, a_x on a flat road
    // without roll, the matrix's definition).
    sv[static_cast<std::size_t>(Signal::LatAccel)] = o.imu_ay_mps2;
    sv[static_cast<std::size_t>(Signal::LongAccel)] = o.imu_ax_mps2;
    sv[static_cast<std::size_t>(Signal::SteeringAngle)] = driver.steering_wheel_angle(t);
    sv[static_cast<std::size_t>(Signal::SteeringRate)] = driver.steering_wheel_rate(t);
    for (std::size_t i = 0; i < kWheels; ++i) {
      sv[static_cast<std::size_t>(Signal::WheelSpeedFL) + i] = s[kOmega0 + i];
      sv[static_cast<std::size_t>(Signal::MotorCurrentFL) + i] =
          in.torque_nm[i] / v.motor_torque_constant_nm_per_a;
    }
    sv[static_cast<std::size_t>(Signal::GroundSpeed)] = s[kVx];
    return sv;
  };

  auto truth_row = [&](std::uint64_t t_us, double t, const State& s, const Inputs& in,
                       const Outputs& o) {
    TruthRow row;
    row.t_us = t_us;
    row.beta = std::atan2(s[kVy], s[kVx]);
    row.mu = driver.road_mu(t, s[kDist], 0.0);
    row.vx = s[kVx];
    row.vy = s[kVy];
    row.yaw_rate = s[kR];
    row.lat_accel = o.ay_mps2;
    row.long_accel = o.ax_mps2;
    row.steering_wheel_angle = driver.steering_wheel_angle(t);
    row.steering_wheel_rate = driver.steering_wheel_rate(t);
    row.road_wheel_angle = in.road_wheel_angle_rad;
    row.alpha_f = 0.5 * (o.slip_angle_rad[FL] + o.slip_angle_rad[FR]);
    row.alpha_r = 0.5 * (o.slip_angle_rad[RL] + o.slip_angle_rad[RR]);
    row.fy_f = o.fy_n[FL] + o.fy_n[FR];
    row.fy_r = o.fy_n[RL] + o.fy_n[RR];
    row.fx_f = o.fx_n[FL] + o.fx_n[FR];
    row.fx_r = o.fx_n[RL] + o.fx_n[RR];
    row.n_yaw = o.direct_yaw_moment_nm;
    for (std::size_t i = 0; i < kWheels; ++i) {
      row.slip[i] = o.slip_ratio[i];
      row.fz[i] = o.fz_n[i];
      row.omega[i] = s[kOmega0 + i];
      row.torque[i] = in.torque_nm[i];
      row.fx[i] = o.fx_n[i];
      row.fy[i] = o.fy_n[i];
      row.mu_wheel[i] = in.mu_road[i];
    }
    row.x = s[kX];
    row.y = s[kY];
    row.psi = s[kPsi];
    row.distance = s[kDist];
    row.u_f = o.utilisation[0];
    row.u_r = o.utilisation[1];
    row.u = std::max(row.u_f, row.u_r);
    row.peak_ratio = o.peak_ratio;
    row.roll = o.roll_rad;
    row.imu_lat_accel = o.imu_ay_mps2;
    row.imu_long_accel = o.imu_ax_mps2;
    return row;
  };

  auto emit = [&](std::size_t f, std::uint64_t t_us, const SignalValues& truth_now) {
    Sender& s = senders[f];
    const double t = static_cast<double>(t_us) * 1e-6;
    SensorMessage m;
    m.time_us = t_us;
    m.frame = static_cast<SensorFrame>(f);
    std::array<Signal, 3> sigs{};
    const std::size_t n = frame_signals(m.frame, sigs);
    for (std::size_t k = 0; k < n; ++k) {
      const auto si = static_cast<std::size_t>(sigs[k]);
      const SensorChannel& ch = sc.sensors.channels[si];
      const double truth_value = ch.scale == 1.0 ? truth_now[si] : ch.scale * truth_now[si];
      double value = truth_value + ch.bias + ch.noise_std * noise[si].normal();
      for (const Fault& fl : sc.faults) {
        if (fl.type == FaultType::Bias && t >= fl.start_s && t < fl.end_s &&
            std::find(fl.signals.begin(), fl.signals.end(), sigs[k]) != fl.signals.end()) {
          value += fl.value;
        }
      }
      if (ch.resolution > 0.0) value = std::round(value / ch.resolution) * ch.resolution;
      m.values[k] = value;
      m.valid[k] = true;
    }
    bool drop = false;
    bool hold = false;
    bool stuck = false;
    Corruption corruption = Corruption::None;
    for (std::size_t fi = 0; fi < sc.faults.size(); ++fi) {
      const Fault& fl = sc.faults[fi];
      if (!(t >= fl.start_s && t < fl.end_s)) continue;
      const bool hits_frame =
          std::find(fl.frames.begin(), fl.frames.end(), m.frame) != fl.frames.end();
      if (fl.type == FaultType::Invalid) {
        for (std::size_t k = 0; k < n; ++k) {
          if (hits_frame ||
              std::find(fl.signals.begin(), fl.signals.end(), sigs[k]) != fl.signals.end())
            m.valid[k] = false;
        }
        continue;
      }
      if (!hits_frame) continue;
      const std::uint32_t count = s.fault_count[fi]++;
      switch (fl.type) {
        case FaultType::Dropout:
          drop = true;
          hold = hold || fl.hold_counter;
          break;
        case FaultType::StuckCounter:
          stuck = true;
          break;
        case FaultType::BadCrc:
          if (count % fl.every == 0) corruption = Corruption::BadCrc;
          break;
        case FaultType::BadDlc:
          if (count % fl.every == 0 && corruption == Corruption::None) corruption = Corruption::BadDlc;
          break;
        case FaultType::Bias:
        case FaultType::Invalid:
          break;
      }
    }
    if (drop) {
      ++out.dropped[f];
      if (!hold) s.next_counter = static_cast<std::uint8_t>((s.next_counter + 1u) & 0x0Fu);
      return;
    }
    if (stuck && s.any_sent) {
      m.counter = s.last_counter;
      m.stuck_counter = true;
    } else {
      m.counter = s.next_counter;
      s.last_counter = s.next_counter;
      s.next_counter = static_cast<std::uint8_t>((s.next_counter + 1u) & 0x0Fu);
    }
    m.corruption = corruption;
    // What a receiver does with it (can-matrix.md): a corrupted frame, or one whose
    // counter repeats the last accepted one, is rejected. Besides stuck counters,
    // the latter happens after a dropout of a multiple of 16 frames.
    const bool rejected = corruption != Corruption::None ||
                          (s.any_accepted && m.counter == s.accepted_counter);
    if (rejected) {
      ++out.rejected_on_purpose[f];
      if (corruption == Corruption::BadDlc) {
        ++out.rejected_dlc[f];
      } else if (corruption == Corruption::BadCrc) {
        ++out.rejected_crc[f];
      } else {
        ++out.rejected_counter[f];
      }
    } else {
      s.any_accepted = true;
      s.accepted_counter = m.counter;
    }
    s.any_sent = true;
    ++out.transmitted[f];
    out.messages.push_back(m);
  };

  std::uint64_t t_us = 0;
  double t = 0.0;
  Inputs in = driver.inputs(t, x, dt, false);
  Outputs o;
  State dx;
  derivatives(v, x, in, dx, &o);
  SignalValues prev_signals = signals_of(t, x, in, o);
  // Signal history for the senders' latency: the values at the last steps, a
  // ring indexed by step number (the largest latency plus two steps).
  double max_latency_s = 0.0;
  for (double l : sc.sensors.latency_s) max_latency_s = std::max(max_latency_s, l);
  const std::size_t history_len =
      max_latency_s > 0.0
          ? static_cast<std::size_t>(std::ceil(max_latency_s * 1e6 / static_cast<double>(opt.step_us))) + 3
          : 0;
  std::vector<SignalValues> history(history_len);
  if (history_len > 0) history[0] = prev_signals;
  // The signals at time tq_us (>= 0, <= the current step), interpolated between steps.
  auto delayed = [&](std::int64_t tq_us, std::uint64_t step_now) {
    if (tq_us <= 0) return history[0 % history_len];
    const auto tq = static_cast<std::uint64_t>(tq_us);
    std::uint64_t k = tq / opt.step_us;
    const std::uint64_t oldest = step_now + 1 >= history_len ? step_now + 1 - history_len : 0;
    if (k < oldest) k = oldest;  // cannot happen with the sizing above
    if (k >= step_now) return history[step_now % history_len];
    const double w = static_cast<double>(tq - k * opt.step_us) / static_cast<double>(opt.step_us);
    return lerp(history[k % history_len], history[(k + 1) % history_len], w);
  };
  // A tq before the run's start holds the first value (history[0] is step 0 until overwritten;
  // then tq > 0 always, because the ring covers the largest latency).
  out.truth.reserve(duration_us / opt.step_us / std::max<std::uint32_t>(opt.truth_every, 1) + 2);
  out.truth.push_back(truth_row(t_us, t, x, in, o));
  std::uint64_t step = 0;
  while (t_us < duration_us) {
    in = driver.inputs(t, x, dt, true);
    rk4_step(v, x, in, dt);
    const std::uint64_t t_prev_us = t_us;
    t_us += opt.step_us;
    t = static_cast<double>(t_us) * 1e-6;
    ++step;
    in = driver.inputs(t, x, dt, false);
    derivatives(v, x, in, dx, &o);
    const SignalValues now_signals = signals_of(t, x, in, o);
    if (history_len > 0) history[step % history_len] = now_signals;
    for (std::size_t f = 0; f < kFrameCount; ++f) {
      Sender& s = senders[f];
      if (!s.enabled) continue;
      while (s.next_time_us <= t_us) {
        const double lat = sc.sensors.latency_s[f];
        if (lat > 0.0) {
          const auto lat_us = static_cast<std::int64_t>(std::llround(lat * 1e6));
          emit(f, s.next_time_us,
               delayed(static_cast<std::int64_t>(s.next_time_us) - lat_us, step));
        } else {
          const double w = static_cast<double>(s.next_time_us - t_prev_us) /
                           static_cast<double>(opt.step_us);
          emit(f, s.next_time_us, lerp(prev_signals, now_signals, w));
        }
        ++s.index;
        const std::int64_t j = s.jitter.uniform_int(-jitter_us, jitter_us);
        s.next_time_us = static_cast<std::uint64_t>(static_cast<std::int64_t>(
                             s.phase_us + s.index * kSendPeriodUs) + j);
      }
    }
    prev_signals = now_signals;
    if (opt.truth_every <= 1 || step % opt.truth_every == 0) {
      out.truth.push_back(truth_row(t_us, t, x, in, o));
    }
    bool finite = true;
    for (double e : x) finite = finite && std::isfinite(e);
    if (!finite) {
      error = sc.path + ": the simulation diverged at t = " + std::to_string(t) + " s";
      return false;
    }
  }
  std::stable_sort(out.messages.begin(), out.messages.end(),
                   [](const SensorMessage& a, const SensorMessage& b) {
                     if (a.time_us != b.time_us) return a.time_us < b.time_us;
                     return a.frame < b.frame;
                   });
  return true;
}

bool scale_excitation(Scenario& sc, double k, std::string& error) {
  if (!sc.steering_rad.empty()) {
    sc.steering_rad.scale *= k;
    return true;
  }
  DriveConfig& d = sc.drive;
  if (d.mode == DriveMode::Torque &&
      !(d.torque_all_nm.empty() && d.torque_front_nm.empty() && d.torque_rear_nm.empty())) {
    d.torque_all_nm.scale *= k;
    d.torque_front_nm.scale *= k;
    d.torque_rear_nm.scale *= k;
    return true;
  }
  error = sc.path + ": no excitation to scale (a steering profile, or torque profiles in mode \"torque\")";
  return false;
}

bool reach_utilisation(Scenario& sc, const Params& vehicle, const SimOptions& opt, double target,
                       double tolerance, double window_s, ReachResult& out, std::string& error,
                       ReachMeasure measure) {
  out = ReachResult{};
  const Scenario base = sc;
  // Bracketing steps of 1.25: u need not grow monotonically with the excitation (past a
  // peaky tire's force peak a wheel spins up or an axle slides and u falls), so the
  // steps must not jump over the band where u >= target; from just below the target a
  // step of 1.25 lands below 1.25 (target + tolerance), short of a tire's peak for the
  // matrix's levels up to 0.75. 32 steps span a factor of 1.25^32 = 1300.
  constexpr double kStep = 1.25;
  constexpr int kMaxSteps = 32;
  auto level = [&](double k, double& u) {
    Scenario trial = base;
    if (!scale_excitation(trial, k, error)) return false;
    SimResult r;
    ++out.runs;
    // A run that diverges (a spin far past the limit) counts as "too much".
    if (!simulate(trial, vehicle, opt, r, error)) {
      u = measure == ReachMeasure::PeakRatio ? 1.0e3 : 2.0;
    } else {
      u = measure == ReachMeasure::PeakRatio ? sustained_peak_ratio(r.truth, window_s)
                                              : sustained_utilisation(r.truth, window_s);
    }
    error.clear();
    return true;
  };
  double best_k = 1.0, best_u = -1.0;
  auto consider = [&](double k, double u) {
    if (best_u < 0.0 || std::fabs(u - target) < std::fabs(best_u - target)) {
      best_k = k;
      best_u = u;
    }
  };
  // Bracket: lo (u < target) < hi (u >= target).
  double lo = 0.0;
  double hi = 0.0;
  double u1 = 0.0;
  if (!level(1.0, u1)) return false;
  consider(1.0, u1);
  if (u1 >= target) {
    hi = 1.0;
  } else {
    // Up from k = 1 ...
    double k = 1.0;
    for (int i = 0; i < kMaxSteps && hi == 0.0; ++i) {
      const double prev = k;
      k *= kStep;
      double u = 0.0;
      if (!level(k, u)) return false;
      consider(k, u);
      if (u >= target) {
        hi = k;
        lo = prev;
      }
    }
    // ... or, when k = 1 is already past a cliff (a spinning wheel), down from it.
    k = 1.0;
    for (int i = 0; i < kMaxSteps && hi == 0.0; ++i) {
      k /= kStep;
      double u = 0.0;
      if (!level(k, u)) return false;
      consider(k, u);
      if (u >= target) hi = k;
    }
    if (hi == 0.0) {
      error = sc.path + ": no excitation between 1.25^-32 and 1.25^32 times the scenario's reaches a " +
              (measure == ReachMeasure::PeakRatio ? "sustained axle peak ratio of " : "sustained utilisation of ") +
              std::to_string(target) + " (best " + std::to_string(best_u) + ")";
      return false;
    }
  }
  // Below hi, the largest step down where u < target.
  for (int i = 0; i < kMaxSteps && lo == 0.0; ++i) {
    const double k = hi / kStep;
    double u = 0.0;
    if (!level(k, u)) return false;
    consider(k, u);
    if (u < target) {
      lo = k;
    } else {
      hi = k;
    }
  }
  if (lo == 0.0) lo = hi / kStep;  // target reached down to 1.25^-32: keep the smallest
  for (int i = 0; i < 40 && std::fabs(best_u - target) > tolerance; ++i) {
    const double k = lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi;
    double u = 0.0;
    if (!level(k, u)) return false;
    consider(k, u);
    if (u < target) {
      lo = k;
    } else {
      hi = k;
    }
    if (hi - lo < 1e-6 * hi) break;
  }
  out.scale = best_k;
  out.achieved = best_u;
  return scale_excitation(sc, best_k, error);
}

}  // namespace betamu::sim
