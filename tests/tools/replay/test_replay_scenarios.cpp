// Replay of EVERY shipped scenario (config/scenarios/*.toml) through the
// firmware's own control task, in-process: betamu_sim (seed 1, the default
// vehicle) -> candump records -> betamu_replay. For each scenario:
//   - one BETA_MU and one OBSERVER_STATE per period, stamped with the tick,
//     alive counters +1 mod 16 from 0 (never repeated), DLC 8, CRCs right,
//     the frames decode to the values the task reported;
//   - every output finite and in range (beta, mu, speed, slip angles, yaw rate,
//     FaultCode 0..9), also behind BetaValid = 0 and in the linear shadow;
//   - beta error against the simulator's truth (RMS over the ticks with
//     BetaValid) within the thresholds of the table below;
//   - fault scenarios: flags and FaultCode follow can-matrix.md while each
//     injected fault lasts, and BetaValid is back and its code gone within
//     200 ms after it ends.
// A shipped scenario missing from the table fails the test (so a new one gets
// thresholds).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "betamu/canlog/candump_log.hpp"
#include "betamu/config/loader.hpp"
#include "betamu/params_hash.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/replay/replay.hpp"
#include "betamu/sim/can_output.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/simulator.hpp"

#include <CppUTest/TestHarness.h>

namespace protocol = betamu::protocol;
namespace sim = betamu::sim;
using betamu::replay::ReplayResult;

namespace {

/// Beta RMS error bounds, deg, over the ticks with BetaValid (seed 1): 1.5 x
/// the value measured when the bounds were last set, + 0.3 deg, rounded up to
/// 0.1 deg, for the published (nonlinear) beta and for the linear baseline
/// (beta_linear). `test_replay_scenarios -v` prints the measured values; a
/// change that makes a scenario worse than its bound must say why.
struct Bound {
  const char* scenario;
  double linear_max_deg;
  double nonlinear_max_deg;
};

// clang-format off
const Bound kBounds[] = {
    {"fault_bad_crc",                1.3, 0.6},  // measured: linear 0.610, nonlinear 0.174
    {"fault_bad_dlc",                1.3, 0.8},  // measured: linear 0.645, nonlinear 0.305
    {"fault_dropout",                1.4, 0.9},  // measured: linear 0.667, nonlinear 0.342
    {"fault_gyro_bias",              1.0, 0.5},  // measured: linear 0.405, nonlinear 0.103
    {"fault_stuck_counter",          1.3, 0.7},  // measured: linear 0.618, nonlinear 0.245
    {"fault_valid_cleared",          1.3, 0.8},  // measured: linear 0.628, nonlinear 0.307
    {"fig4_lane_change",             1.3, 0.6},  // measured: linear 0.611, nonlinear 0.164
    {"fig4_lane_change_ground_speed", 1.3, 0.6},  // measured: linear 0.611, nonlinear 0.164
    {"fig4_lane_change_mf",          1.1, 0.4},  // measured: linear 0.484, nonlinear 0.048
    {"fig5_const_steer_accel",       1.5, 0.5},  // measured: linear 0.799, nonlinear 0.107
    {"fig5_const_steer_accel_mf",    1.2, 0.5},  // measured: linear 0.562, nonlinear 0.129
    {"fig5_const_steer_accel_mu05",  1.5, 0.4},  // measured: linear 0.761, nonlinear 0.035
    {"fig5_const_steer_accel_mu05_mf", 1.3, 0.4},  // measured: linear 0.601, nonlinear 0.023
    {"fig6_cstiff_minus30",          0.7, 0.5},  // measured: linear 0.233, nonlinear 0.114
    {"fig6_cstiff_plus30",           2.4, 0.5},  // measured: linear 1.363, nonlinear 0.130
    {"fig7_mu_mismatch",             1.3, 0.4},  // measured: linear 0.618, nonlinear 0.040
    {"fig7_mu_mismatch_mf",          1.0, 0.4},  // measured: linear 0.446, nonlinear 0.058
    {"fig8_steer90_40kmh",           0.9, 0.4},  // measured: linear 0.386, nonlinear 0.018
    {"fig8_steer90_40kmh_mf",        0.6, 0.4},  // measured: linear 0.196, nonlinear 0.038
    {"fig9_steer90_60kmh",           2.3, 0.5},  // measured: linear 1.306, nonlinear 0.129
    {"fig9_steer90_60kmh_mf",        1.9, 0.4},  // measured: linear 1.030, nonlinear 0.028
    {"low_speed_reverse",            0.3, 0.3},  // measured: linear 0.000, nonlinear 0.000
    {"mu_step_dry_wet",              1.2, 0.6},  // measured: linear 0.592, nonlinear 0.156
    {"mu_step_dry_wet_mf",           1.0, 0.6},  // measured: linear 0.418, nonlinear 0.147
    {"mu_traction_03",               0.4, 0.4},  // measured: linear 0.001, nonlinear 0.001
    {"mu_traction_05",               0.4, 0.4},  // measured: linear 0.001, nonlinear 0.001
    {"mu_traction_08",               0.4, 0.4},  // measured: linear 0.001, nonlinear 0.001
    {"mu_traction_08_mf",            0.4, 0.4},  // measured: linear 0.001, nonlinear 0.002
    {"sine_dwell_80kmh",             1.5, 0.5},  // measured: linear 0.797, nonlinear 0.108
    {"sine_dwell_80kmh_mf",          1.4, 0.5},  // measured: linear 0.711, nonlinear 0.132
    {"start_at_speed_corner",        1.3, 0.4},  // measured: linear 0.608, nonlinear 0.050 (arctan law)
    {"traction_low_mu_then_corner",  0.9, 0.4},  // measured: linear 0.357, nonlinear 0.039
    {"yaw_moment_step",              0.4, 0.4},  // measured: linear 0.033, nonlinear 0.007
};
// clang-format on

const Bound* find_bound(const std::string& name) {
  for (const Bound& b : kBounds) {
    if (name == b.scenario) return &b;
  }
  return nullptr;
}

constexpr double kPi = 3.14159265358979323846;
double deg(double rad) { return rad * 180.0 / kPi; }

struct Simulated {
  sim::Scenario scenario;
  sim::SimResult sim;
  ReplayResult replay;
  std::uint64_t t0_us = 0;     ///< first frame, log clock
  std::uint64_t last_us = 0;   ///< last frame, log clock
  std::uint64_t period_us = 0;
  betamu::Params params;       ///< the vehicle replayed
};

void simulate_and_replay(const std::string& name, Simulated& s) {
  betamu::Params vehicle;
  std::string error;
  CHECK_TRUE_TEXT(betamu::config::load_vehicle_file(betamu::config::default_vehicle_path(), vehicle, error),
                  error.c_str());
  CHECK_TRUE_TEXT(sim::load_scenario(name, s.scenario, error), error.c_str());
  sim::SimOptions opt;
  opt.seed = 1;
  CHECK_TRUE_TEXT(sim::simulate(s.scenario, vehicle, opt, s.sim, error), error.c_str());
  const std::vector<betamu::hal::TimedCanFrame> frames = sim::to_timed_frames(s.sim.messages);
  CHECK_TRUE(!frames.empty());
  std::vector<betamu::canlog::LogRecord> log;
  log.reserve(frames.size());
  for (const auto& f : frames) {
    betamu::canlog::LogRecord r;
    r.time_us = f.time_us;
    r.iface = "vcan0";
    r.frame = f.frame;
    log.push_back(r);
  }
  s.t0_us = log.front().time_us;
  s.last_us = log.front().time_us;
  for (const auto& r : log) {
    s.t0_us = std::min(s.t0_us, r.time_us);
    s.last_us = std::max(s.last_us, r.time_us);
  }
  betamu::replay::ReplayOptions ro;
  ro.params = vehicle;
  ro.linear_baseline = true;
  CHECK_TRUE_TEXT(betamu::replay::run_replay(log, ro, s.replay, error), error.c_str());
  s.period_us = betamu::period_us(vehicle);
  s.params = vehicle;
}

/// Truth beta at a tick (log clock): the truth row nearest in time.
double truth_beta(const Simulated& s, std::uint64_t tick_us) {
  const auto& tr = s.sim.truth;
  const double t_sim = static_cast<double>(tick_us - sim::kEpochUs);
  auto it = std::lower_bound(tr.begin(), tr.end(), t_sim,
                             [](const sim::TruthRow& r, double t) { return static_cast<double>(r.t_us) < t; });
  if (it == tr.end()) return tr.back().beta;
  if (it != tr.begin()) {
    const auto prev = it - 1;
    if (t_sim - static_cast<double>(prev->t_us) < static_cast<double>(it->t_us) - t_sim) return prev->beta;
  }
  return it->beta;
}

bool in(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }

/// Structure of the published frames and range of every output.
void check_frames_and_ranges(const std::string& name, const Simulated& s) {
  const auto& ticks = s.replay.ticks;
  const auto& sent = s.replay.sent;
  const std::uint64_t expect_ticks = (s.last_us - s.t0_us) / s.period_us + 1u;
  UNSIGNED_LONGLONGS_EQUAL_TEXT(expect_ticks, ticks.size(), name.c_str());
  // Three frames per tick, and BETAMU_INFO after them at the first tick and
  // then once a second of tick time (every 1 s / period-th tick).
  const std::uint64_t info_every = 1000000u / s.period_us;
  const std::uint64_t info_count = (ticks.size() + info_every - 1u) / info_every;
  UNSIGNED_LONGLONGS_EQUAL_TEXT(3u * ticks.size() + info_count, sent.size(), name.c_str());
  std::size_t i = 0;  // index of this tick's first frame
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    const auto& tk = ticks[k];
    const std::string where = name + " tick " + std::to_string(k);
    UNSIGNED_LONGLONGS_EQUAL_TEXT(s.t0_us + k * s.period_us, tk.time_us, where.c_str());
    const bool info = k % info_every == 0u;
    CHECK_EQUAL_TEXT(info, tk.report.info_sent, where.c_str());
    const auto& bm = sent[i];
    const auto& os = sent[i + 1];
    const auto& fd = sent[i + 2];
    if (info) {
      const auto& nf = sent[i + 3];
      UNSIGNED_LONGS_EQUAL_TEXT(protocol::kIdBetamuInfo, nf.frame.id, where.c_str());
      UNSIGNED_LONGLONGS_EQUAL_TEXT(tk.time_us, nf.time_us, where.c_str());
      UNSIGNED_LONGS_EQUAL_TEXT(protocol::frame_crc(nf.frame.id, nf.frame.data), nf.frame.data[7],
                                where.c_str());
      UNSIGNED_LONGS_EQUAL_TEXT((k / info_every) % 16u, nf.frame.data[6] & 0x0Fu, where.c_str());
      protocol::BetamuInfoSignals is;
      CHECK_TRUE_TEXT(protocol::unpack_betamu_info(nf.frame, is), where.c_str());
      UNSIGNED_LONGS_EQUAL_TEXT(static_cast<std::uint32_t>(betamu::config_hash(s.params)) & 0xFFFFFFu,
                                is.config_hash24, where.c_str());
    }
    i += info ? 4u : 3u;
    // Exactly one of each per period, in the matrix's order, stamped with the tick.
    UNSIGNED_LONGS_EQUAL_TEXT(protocol::kIdBetaMu, bm.frame.id, where.c_str());
    UNSIGNED_LONGS_EQUAL_TEXT(protocol::kIdObserverState, os.frame.id, where.c_str());
    UNSIGNED_LONGS_EQUAL_TEXT(protocol::kIdFrictionDetail, fd.frame.id, where.c_str());
    UNSIGNED_LONGLONGS_EQUAL_TEXT(tk.time_us, bm.time_us, where.c_str());
    UNSIGNED_LONGLONGS_EQUAL_TEXT(tk.time_us, os.time_us, where.c_str());
    UNSIGNED_LONGLONGS_EQUAL_TEXT(tk.time_us, fd.time_us, where.c_str());
    for (const auto* r : {&bm, &os, &fd}) {
      UNSIGNED_LONGS_EQUAL_TEXT(8, r->frame.len, where.c_str());
      CHECK_FALSE_TEXT(r->frame.extended || r->frame.remote || r->frame.fd, where.c_str());
      UNSIGNED_LONGS_EQUAL_TEXT(protocol::frame_crc(r->frame.id, r->frame.data), r->frame.data[7],
                                where.c_str());
      // Alive counter: 0 on the first tick, +1 mod 16 each period.
      UNSIGNED_LONGS_EQUAL_TEXT(k % 16u, r->frame.data[6] & 0x0Fu, where.c_str());
    }
    // The frames say what the task reported.
    protocol::BetaMuSignals b;
    protocol::ObserverStateSignals o;
    CHECK_TRUE_TEXT(protocol::unpack_beta_mu(bm.frame, b), where.c_str());
    CHECK_TRUE_TEXT(protocol::unpack_observer_state(os.frame, o), where.c_str());
    const auto& rb = tk.report.beta_mu;
    const auto& ro = tk.report.observer_state;
    CHECK_EQUAL_TEXT(rb.status.flags.beta_valid, b.status.flags.beta_valid, where.c_str());
    CHECK_EQUAL_TEXT(rb.status.flags.mu_identified, b.status.flags.mu_identified, where.c_str());
    CHECK_EQUAL_TEXT(rb.status.flags.degraded, b.status.flags.degraded, where.c_str());
    CHECK_EQUAL_TEXT(rb.status.flags.tire_saturation, b.status.flags.tire_saturation,
                     where.c_str());
    UNSIGNED_LONGS_EQUAL_TEXT(ro.fault_code, o.fault_code, where.c_str());
    DOUBLES_EQUAL_TEXT(rb.body_slip_angle_rad, b.body_slip_angle_rad, 0.51e-4, where.c_str());
    DOUBLES_EQUAL_TEXT(rb.road_friction, b.road_friction, 0.51e-3, where.c_str());
    protocol::FrictionDetailSignals d;
    CHECK_TRUE_TEXT(protocol::unpack_friction_detail(fd.frame, d), where.c_str());
    const auto& rd = tk.report.friction_detail;
    DOUBLES_EQUAL_TEXT(rd.mu_lower_bound, d.mu_lower_bound, 0.51e-3, where.c_str());
    DOUBLES_EQUAL_TEXT(rd.mu_uncertainty, d.mu_uncertainty, 0.51e-3, where.c_str());
    DOUBLES_EQUAL_TEXT(rd.cornering_scale, d.cornering_scale, 0.51e-3, where.c_str());
    CHECK_EQUAL_TEXT(rd.status.flags.lower_bound_valid, d.status.flags.lower_bound_valid,
                     where.c_str());
    CHECK_EQUAL_TEXT(rd.status.flags.mu_from_longitudinal, d.status.flags.mu_from_longitudinal,
                     where.c_str());
    CHECK_EQUAL_TEXT(rd.status.flags.mu_from_lateral, d.status.flags.mu_from_lateral,
                     where.c_str());
    CHECK_EQUAL_TEXT(rd.status.flags.mu_held, d.status.flags.mu_held, where.c_str());
    CHECK_TEXT(!d.status.flags.mu_held || b.status.flags.mu_identified,
               where.c_str());  // held only while identified

    // Ranges (finite behind BetaValid = 0 too).
    const auto& out = tk.report.outputs;
    CHECK_TEXT(in(out.beta_rad, -kPi, kPi), where.c_str());
    CHECK_TEXT(in(out.mu, 0.05, 2.0), where.c_str());
    CHECK_TEXT(in(out.speed_mps, -100.0, 100.0), where.c_str());
    CHECK_TEXT(in(out.yaw_rate_est_radps, -3.0, 3.0), where.c_str());
    CHECK_TEXT(in(out.alpha_front_rad, -kPi / 2, kPi / 2), where.c_str());
    CHECK_TEXT(in(out.alpha_rear_rad, -kPi / 2, kPi / 2), where.c_str());
    CHECK_TEXT(in(out.mu_confidence, 0.0, 1.0), where.c_str());
    // FRICTION_DETAIL's values: finite and inside their raw range unsaturated.
    CHECK_TEXT(in(out.mu_model, 0.0, 65.535), where.c_str());
    CHECK_TEXT(in(out.mu_lower_bound, 0.0, 65.535), where.c_str());
    CHECK_TEXT(in(out.mu_uncertainty, 0.0, 65.535), where.c_str());
    CHECK_TEXT(in(out.cornering_scale, 0.001, 65.535), where.c_str());
    CHECK_TEXT(in(tk.report.beta_linear_rad, -kPi, kPi), where.c_str());
    CHECK_TEXT(o.fault_code <= 9u, where.c_str());  // 10..15 are not used
    // What the frames carry fits their raw types (no saturation of beta).
    CHECK_TEXT(std::fabs(out.beta_rad) < 3.2767, where.c_str());
  }
}

struct BetaError {
  std::size_t n = 0;
  double rms_deg = 0.0;
  double max_deg = 0.0;
};

BetaError beta_error(const Simulated& s, bool linear) {
  BetaError e;
  double sum = 0.0;
  for (const auto& tk : s.replay.ticks) {
    const bool valid =
        linear ? tk.report.beta_linear_valid : tk.report.beta_mu.status.flags.beta_valid;
    if (!valid) continue;
    const double beta = linear ? tk.report.beta_linear_rad : tk.report.outputs.beta_rad;
    const double d = deg(beta - truth_beta(s, tk.time_us));
    sum += d * d;
    e.max_deg = std::max(e.max_deg, std::fabs(d));
    ++e.n;
  }
  e.rms_deg = e.n > 0 ? std::sqrt(sum / static_cast<double>(e.n)) : 0.0;
  return e;
}

/// The code an input's loss raises, and whether BetaValid must drop.
struct FaultExpectation {
  unsigned code = 0;        ///< FaultCode (0: none, Degraded only)
  bool beta_invalid = false;
};

FaultExpectation missing_input(sim::SensorFrame f) {
  switch (f) {
    case sim::SensorFrame::Imu: return {1, true};
    case sim::SensorFrame::Steering: return {2, true};
    case sim::SensorFrame::GroundSpeed: return {8, false};
    default: return {4, false};
  }
}

/// Ticks (index range) whose time on the simulation clock is in [a, b).
void tick_range(const Simulated& s, double a_s, double b_s, std::size_t& first, std::size_t& end) {
  first = s.replay.ticks.size();
  end = 0;
  for (std::size_t k = 0; k < s.replay.ticks.size(); ++k) {
    const double t = static_cast<double>(s.replay.ticks[k].time_us - sim::kEpochUs) * 1e-6;
    if (t >= a_s && t < b_s) {
      first = std::min(first, k);
      end = k + 1;
    }
  }
}

/// Flags during each injected fault and recovery within 200 ms after it.
void check_faults(const std::string& name, const Simulated& s) {
  const auto& sc = s.scenario;
  const double dur = static_cast<double>(s.last_us - sim::kEpochUs) * 1e-6;
  for (std::size_t fi = 0; fi < sc.faults.size(); ++fi) {
    const sim::Fault& f = sc.faults[fi];
    if (f.type == sim::FaultType::Bias) continue;  // accuracy only (gyro offset estimation)
    const double start = f.start_s;
    const double end = std::min(f.end_s, dur);
    // What must hold during the fault, from start + margin to the end.
    FaultExpectation ex;
    double from = start;
    switch (f.type) {
      case sim::FaultType::Dropout:
        ex = missing_input(f.frames.at(0));
        // The last frame came less than one period before the start: the input is
        // missing (> 100 ms) from start + 101 ms, stale (> 30 ms) from start + 31 ms.
        if (end - start > 0.11) {
          from = start + 0.101;
        } else {
          ex = {0, false};  // only stale: Degraded, no code
          from = start + 0.031;
        }
        break;
      case sim::FaultType::StuckCounter:
        // Every repeated frame is rejected (code 5); > 100 ms: the input is missing too.
        ex = end - start > 0.11 ? missing_input(f.frames.at(0)) : FaultExpectation{5, false};
        from = end - start > 0.11 ? start + 0.101 : start + 0.02;
        break;
      case sim::FaultType::BadCrc:
      case sim::FaultType::BadDlc:
        ex = {5, false};
        from = start + 0.02;
        break;
      case sim::FaultType::Invalid:
        if (!f.signals.empty()) {
          const sim::Signal sg = f.signals.at(0);
          ex = missing_input(sim::frame_of(sg));
          if (sg == sim::Signal::LongAccel || sg == sim::Signal::SteeringRate) ex = {0, false};
        } else {
          ex = missing_input(f.frames.at(0));
        }
        from = start + 0.015;  // Valid 0 is missing at once (next frame)
        break;
      case sim::FaultType::Bias:
        break;
    }
    const std::string tag = name + " fault " + std::to_string(fi);
    // A fault shorter than its margin (one bad frame): its code shows for 100 ms.
    const double until = (f.type == sim::FaultType::BadCrc || f.type == sim::FaultType::BadDlc)
                             ? std::max(end, start + 0.06)
                             : end;
    std::size_t a = 0, b = 0;
    tick_range(s, from, until, a, b);
    CHECK_TEXT(a < b, (tag + ": no tick inside the fault").c_str());
    for (std::size_t k = a; k < b; ++k) {
      const auto& r = s.replay.ticks[k].report;
      const std::string where = tag + " tick " + std::to_string(k);
      CHECK_TRUE_TEXT(r.beta_mu.status.flags.degraded, (where + ": Degraded").c_str());
      if (ex.code != 0) {
        // The published code is the smallest active one: ours or a smaller one.
        const unsigned fc = r.observer_state.fault_code;
        CHECK_TEXT(fc != 0 && fc <= ex.code, (where + ": FaultCode " + std::to_string(fc)).c_str());
        CHECK_TEXT(r.decision.active_codes & (1u << ex.code),
                   (where + ": code " + std::to_string(ex.code) + " not active").c_str());
      }
      if (ex.beta_invalid)
        CHECK_FALSE_TEXT(r.beta_mu.status.flags.beta_valid, (where + ": BetaValid").c_str());
    }
    // Recovery: from 200 ms after the end (code 5: after its 100 ms hold) for
    // 100 ms, or until the next fault starts.
    double next = dur;
    for (const sim::Fault& g : sc.faults) {
      if (g.start_s >= end && g.start_s < next && g.type != sim::FaultType::Bias) next = g.start_s;
    }
    const double rec_from = end + 0.2;
    const double rec_to = std::min(rec_from + 0.1, next);
    if (rec_to <= rec_from) continue;
    tick_range(s, rec_from, rec_to, a, b);
    for (std::size_t k = a; k < b; ++k) {
      const auto& r = s.replay.ticks[k].report;
      const std::string where = tag + " recovery tick " + std::to_string(k);
      CHECK_FALSE_TEXT(r.beta_mu.status.flags.degraded, (where + ": still Degraded").c_str());
      CHECK_TRUE_TEXT(r.beta_mu.status.flags.beta_valid, (where + ": BetaValid not back").c_str());
      if (ex.code != 0) {
        CHECK_FALSE_TEXT(r.decision.active_codes & (1u << ex.code),
                         (where + ": code " + std::to_string(ex.code) + " still active").c_str());
      }
      CHECK_FALSE_TEXT(r.decision.active_codes & (1u << 5), (where + ": code 5 still active").c_str());
    }
  }
}

void replay_scenario(const std::string& name) {
  const Bound* bound = find_bound(name);
  CHECK_TRUE_TEXT(bound != nullptr, ("no thresholds for shipped scenario " + name).c_str());
  Simulated s;
  simulate_and_replay(name, s);
  check_frames_and_ranges(name, s);
  const BetaError nl = beta_error(s, false);
  const BetaError lin = beta_error(s, true);
  std::printf("\n  %-32s ticks %5zu  nonlinear RMS %7.3f max %7.3f deg (%5zu valid)  "
              "linear RMS %6.3f max %6.3f deg (%5zu valid)",
              name.c_str(), s.replay.ticks.size(), nl.rms_deg, nl.max_deg, nl.n, lin.rms_deg,
              lin.max_deg, lin.n);
  // A scenario that never gives BetaValid would pass the bounds trivially; only
  // the slow reversing one may (BetaValid 0 below min_speed and reversing).
  if (name != "low_speed_reverse") {
    CHECK_TEXT(2u * nl.n >= s.replay.ticks.size(), (name + ": BetaValid on fewer than half the ticks").c_str());
    CHECK_TEXT(2u * lin.n >= s.replay.ticks.size(), (name + ": linear valid on fewer than half the ticks").c_str());
  }
  CHECK_TEXT(lin.rms_deg <= bound->linear_max_deg,
             (name + ": linear baseline beta RMS " + std::to_string(lin.rms_deg) + " deg").c_str());
  CHECK_TEXT(nl.rms_deg <= bound->nonlinear_max_deg,
             (name + ": beta RMS " + std::to_string(nl.rms_deg) + " deg").c_str());
  check_faults(name, s);
}

}  // namespace

TEST_GROUP(replay_scenarios_a){};
TEST_GROUP(replay_scenarios_b){};

TEST(replay_scenarios_a, every_shipped_scenario_has_thresholds) {
  const std::vector<std::string> names = sim::list_scenarios();
  CHECK_TRUE(names.size() >= 30u);
  for (const auto& n : names) {
    CHECK_TRUE_TEXT(find_bound(n) != nullptr, ("no thresholds for shipped scenario " + n).c_str());
  }
  for (const Bound& b : kBounds) {
    CHECK_TRUE_TEXT(std::find(names.begin(), names.end(), b.scenario) != names.end(),
                    (std::string("not shipped any more: ") + b.scenario).c_str());
  }
}

// One test per scenario (they run in the table's order).
#define BETAMU_SCENARIO_TEST(group, name) \
  TEST(group, name) { replay_scenario(#name); }

BETAMU_SCENARIO_TEST(replay_scenarios_a, fault_bad_crc)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fault_bad_dlc)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fault_dropout)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fault_gyro_bias)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fault_stuck_counter)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fault_valid_cleared)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig4_lane_change)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig4_lane_change_ground_speed)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig4_lane_change_mf)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig5_const_steer_accel)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig5_const_steer_accel_mf)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig5_const_steer_accel_mu05)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig5_const_steer_accel_mu05_mf)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig6_cstiff_minus30)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig6_cstiff_plus30)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig7_mu_mismatch)
BETAMU_SCENARIO_TEST(replay_scenarios_a, fig7_mu_mismatch_mf)
BETAMU_SCENARIO_TEST(replay_scenarios_b, fig8_steer90_40kmh)
BETAMU_SCENARIO_TEST(replay_scenarios_b, fig8_steer90_40kmh_mf)
BETAMU_SCENARIO_TEST(replay_scenarios_b, fig9_steer90_60kmh)
BETAMU_SCENARIO_TEST(replay_scenarios_b, fig9_steer90_60kmh_mf)
BETAMU_SCENARIO_TEST(replay_scenarios_b, low_speed_reverse)
BETAMU_SCENARIO_TEST(replay_scenarios_b, mu_step_dry_wet)
BETAMU_SCENARIO_TEST(replay_scenarios_b, mu_step_dry_wet_mf)
BETAMU_SCENARIO_TEST(replay_scenarios_b, mu_traction_03)
BETAMU_SCENARIO_TEST(replay_scenarios_b, mu_traction_05)
BETAMU_SCENARIO_TEST(replay_scenarios_b, mu_traction_08)
BETAMU_SCENARIO_TEST(replay_scenarios_b, mu_traction_08_mf)
BETAMU_SCENARIO_TEST(replay_scenarios_b, sine_dwell_80kmh)
BETAMU_SCENARIO_TEST(replay_scenarios_b, sine_dwell_80kmh_mf)
BETAMU_SCENARIO_TEST(replay_scenarios_b, traction_low_mu_then_corner)
BETAMU_SCENARIO_TEST(replay_scenarios_b, yaw_moment_step)

