// Tests of the shipped scenarios, the sensors' CAN output and the scenario
// loader: every scenario runs and its log decodes cleanly with the codec (no
// rejected frame except the ones a fault scenario injects), same seed same
// bytes, send schedules, faults, loader errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"
#include "betamu/canlog/candump_log.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/rx_check.hpp"
#include "betamu/sim/can_output.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/simulator.hpp"
#include "betamu/sim/truth_csv.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::sim;
namespace proto = betamu::protocol;

namespace {

struct Decoded {
  std::uint64_t time_us = 0;
  betamu::hal::CanFrame frame;
};

/// Parses the log text with the shared candump reader.
std::vector<Decoded> parse_log(const std::string& text, std::string& iface) {
  std::vector<Decoded> out;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    betamu::canlog::LogRecord rec;
    bool is_record = false;
    std::string reason;
    if (!betamu::canlog::parse_line(line, rec, is_record, reason)) {
      FAIL(("unparsable log line: " + line + ": " + reason).c_str());
    }
    CHECK(is_record);
    iface = rec.iface;
    out.push_back({rec.time_us, rec.frame});
  }
  return out;
}

const std::uint32_t kIds[kFrameCount] = {proto::kIdImu,
                                         proto::kIdSteering,
                                         proto::kIdWheelSpeedFront,
                                         proto::kIdWheelSpeedRear,
                                         proto::kIdMotorCurrentFront,
                                         proto::kIdMotorCurrentRear,
                                         proto::kIdGroundSpeed};

Scenario load(const std::string& name) {
  Scenario sc;
  std::string error;
  if (!load_scenario(name, sc, error)) FAIL(error.c_str());
  return sc;
}

SimResult simulate_ok(const Scenario& sc, std::uint64_t seed = 1, std::uint32_t truth_every = 10) {
  SimResult r;
  std::string error;
  SimOptions opt;
  opt.seed = seed;
  opt.truth_every = truth_every;
  if (!simulate(sc, betamu::default_params(), opt, r, error)) FAIL(error.c_str());
  return r;
}

std::string log_text(const SimResult& r) {
  std::ostringstream os;
  write_candump_log(os, r.messages);
  return os.str();
}

std::string truth_text(const SimResult& r) {
  std::ostringstream os;
  write_truth_csv(os, r.truth);
  return os.str();
}

/// Decodes a frame's signals with the codec into the message's value order.
std::size_t decode_values(const betamu::hal::CanFrame& f, std::array<double, 3>& v,
                          std::array<bool, 3>& valid) {
  switch (f.id) {
    case proto::kIdImu: {
      proto::ImuSignals s;
      CHECK(proto::unpack_imu(f, s));
      v = {s.yaw_rate_radps, s.lat_accel_mps2, s.long_accel_mps2};
      valid = {s.yaw_rate_valid, s.lat_accel_valid, s.long_accel_valid};
      return 3;
    }
    case proto::kIdSteering: {
      proto::SteeringSignals s;
      CHECK(proto::unpack_steering(f, s));
      v = {s.angle_rad, s.rate_radps, 0.0};
      valid = {s.angle_valid, s.angle_valid, false};
      return 2;
    }
    case proto::kIdWheelSpeedFront:
    case proto::kIdWheelSpeedRear: {
      proto::WheelSpeedSignals s;
      CHECK(proto::unpack_wheel_speed(f, s));
      v = {s.left_radps, s.right_radps, 0.0};
      valid = {s.left_valid, s.right_valid, false};
      return 2;
    }
    case proto::kIdMotorCurrentFront:
    case proto::kIdMotorCurrentRear: {
      proto::MotorCurrentSignals s;
      CHECK(proto::unpack_motor_current(f, s));
      v = {s.left_a, s.right_a, 0.0};
      valid = {s.left_valid, s.right_valid, false};
      return 2;
    }
    default: {
      proto::GroundSpeedSignals s;
      CHECK(proto::unpack_ground_speed(f, s));
      v = {s.long_speed_mps, 0.0, 0.0};
      valid = {s.valid, false, false};
      return 1;
    }
  }
}

double lsb_of(std::uint32_t id, std::size_t k) {
  switch (id) {
    case proto::kIdImu: return k == 0 ? proto::kScaleYawRate : proto::kScaleAccel;
    case proto::kIdSteering: return k == 0 ? proto::kScaleSteerAngle : proto::kScaleSteerRate;
    case proto::kIdWheelSpeedFront:
    case proto::kIdWheelSpeedRear: return proto::kScaleWheelSpeed;
    case proto::kIdMotorCurrentFront:
    case proto::kIdMotorCurrentRear: return proto::kScaleMotorCurrent;
    default: return proto::kScaleLongSpeed;
  }
}

/// Share of the available friction an axle uses: sum |F| / sum mu(F_z) F_z of its tires.
double axle_utilisation(const SimResult& r, const TruthRow& row, bool front) {
  TireCorner corner;
  corner.nominal_load_n = r.vehicle.static_load_n(front);
  double used = 0.0, avail = 0.0;
  for (std::size_t i = front ? 0 : 2; i < (front ? 2u : 4u); ++i) {
    used += std::hypot(row.fx[i], row.fy[i]);
    avail += peak_mu(r.vehicle.tire, corner, row.fz[i], row.mu_wheel[i]) * row.fz[i];
  }
  return avail > 0.0 ? used / avail : 0.0;
}

double seconds(const TruthRow& row) { return static_cast<double>(row.t_us) * 1e-6; }

/// The first truth row at or after t_s.
const TruthRow& row_at(const std::vector<TruthRow>& rows, double t_s) {
  for (const auto& r : rows) {
    if (seconds(r) >= t_s) return r;
  }
  return rows.back();
}

bool has_fault(const Scenario& sc, FaultType t) {
  return std::any_of(sc.faults.begin(), sc.faults.end(),
                     [t](const Fault& f) { return f.type == t; });
}

}  // namespace

TEST_GROUP(sim_scenarios){};

TEST(sim_scenarios, the_scenario_library_has_what_the_issues_ask_for) {
  const auto names = list_scenarios();
  for (const char* required :
       {"fig4_lane_change", "fig4_lane_change_mf", "fig5_const_steer_accel",
        "fig5_const_steer_accel_mf", "fig5_const_steer_accel_mu05", "fig6_cstiff_minus30",
        "fig6_cstiff_plus30", "fig7_mu_mismatch", "fig8_steer90_40kmh", "fig8_steer90_40kmh_mf",
        "fig9_steer90_60kmh", "fig9_steer90_60kmh_mf", "traction_low_mu_then_corner",
        "mu_step_dry_wet", "sine_dwell_80kmh", "sine_dwell_80kmh_mf", "low_speed_reverse",
        "fault_dropout", "fault_bad_crc", "fault_stuck_counter", "fault_gyro_bias",
        "fault_valid_cleared", "mu_traction_03", "mu_traction_05", "mu_traction_08",
        "mu_traction_08_mf", "fig7_mu_mismatch_mf"}) {
    CHECK_TEXT(std::find(names.begin(), names.end(), required) != names.end(), required);
  }
}

// Every shipped scenario loads, lasts at most 30 s, runs, and its log decodes
// cleanly: every frame parses, every rejection is one the scenario injected.
TEST(sim_scenarios, every_scenario_runs_and_its_log_decodes_cleanly) {
  const auto names = list_scenarios();
  CHECK(names.size() >= 25);
  for (const auto& name : names) {
    const Scenario sc = load(name);
    CHECK_TEXT(sc.duration_s <= 30.0, name.c_str());
    CHECK_TEXT(!sc.description.empty(), name.c_str());
    const SimResult r = simulate_ok(sc, 1, 50);
    CHECK_TEXT(!r.messages.empty(), name.c_str());
    for (const auto& row : r.truth) {
      CHECK_TEXT(std::isfinite(row.beta) && std::isfinite(row.vx) && std::isfinite(row.fy_f),
                 name.c_str());
    }
    std::string iface;
    const std::vector<Decoded> frames = parse_log(log_text(r), iface);
    STRCMP_EQUAL("vcan0", iface.c_str());
    LONGS_EQUAL(r.messages.size(), frames.size());
    proto::RxCheckTable rx;
    std::array<std::uint32_t, kFrameCount> rejected{};
    // Stuck (repeated-counter) frames are counter failures, not lost frames
    // (can-matrix.md): they count as lost only through a resynchronisation,
    // when the next accepted frame comes more than 100 ms after the last one.
    std::array<std::uint32_t, kFrameCount> stuck{};
    std::array<std::uint32_t, kFrameCount> stuck_pending{};
    std::array<std::uint32_t, kFrameCount> stuck_lost{};
    std::array<std::uint64_t, kFrameCount> last_accept_us{};
    std::array<bool, kFrameCount> any_accept{};
    std::uint64_t last_us = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const Decoded& d = frames[i];
      CHECK_TEXT(d.time_us >= last_us, name.c_str());  // time-ordered log
      last_us = d.time_us;
      CHECK(d.time_us - kEpochUs == r.messages[i].time_us);
      const proto::RxVerdict verdict = rx.check(d.frame, d.time_us);
      CHECK(verdict != proto::RxVerdict::UnknownId);
      const auto fi = static_cast<std::size_t>(r.messages[i].frame);
      if (verdict == proto::RxVerdict::Accepted) {
        if (any_accept[fi] && d.time_us - last_accept_us[fi] > proto::kResyncAfterUs) {
          stuck_lost[fi] += stuck_pending[fi];
        }
        stuck_pending[fi] = 0;
        any_accept[fi] = true;
        last_accept_us[fi] = d.time_us;
      } else if (r.messages[i].stuck_counter && r.messages[i].corruption == Corruption::None) {
        CHECK_TEXT(verdict == proto::RxVerdict::RepeatedCounter, name.c_str());
        ++stuck[fi];
        ++stuck_pending[fi];
      }
      if (verdict != proto::RxVerdict::Accepted) {
        ++rejected[fi];
        // Rejected exactly when the simulator corrupted it or repeated its counter.
        CHECK_TEXT(r.messages[i].corruption != Corruption::None || r.messages[i].stuck_counter ||
                       verdict == proto::RxVerdict::RepeatedCounter,
                   name.c_str());
      }
      // Decoded values equal the simulated sensor values to within the encoding.
      if (r.messages[i].corruption == Corruption::None) {
        std::array<double, 3> v{};
        std::array<bool, 3> valid{};
        const std::size_t n = decode_values(d.frame, v, valid);
        for (std::size_t k = 0; k < n; ++k) {
          // Half an LSB, plus single precision's rounding of the codec.
          DOUBLES_EQUAL(r.messages[i].values[k], v[k],
                        0.5001 * lsb_of(d.frame.id, k) + 1e-6 * std::fabs(v[k]));
        }
      }
    }
    for (std::size_t f = 0; f < kFrameCount; ++f) {
      const proto::RxCheckEntry& e = rx.entry(static_cast<proto::RxMsg>(f));
      LONGS_EQUAL(kIds[f], proto::rx_id_of(static_cast<proto::RxMsg>(f)));
      if (!r.sent[f]) {
        CHECK_TEXT(!e.seen, name.c_str());
        continue;
      }
      const std::string what = name + " " + frame_name(static_cast<SensorFrame>(f));
      CHECK_TEXT(e.seen, what.c_str());
      LONGS_EQUAL_TEXT(r.rejected_on_purpose[f], rejected[f], what.c_str());
      LONGS_EQUAL_TEXT(r.rejected_on_purpose[f],
                       e.crc_failures + e.counter_failures + e.dlc_failures, what.c_str());
      if (!has_fault(sc, FaultType::Dropout) && !has_fault(sc, FaultType::BadCrc) &&
          !has_fault(sc, FaultType::BadDlc) && !has_fault(sc, FaultType::StuckCounter)) {
        LONGS_EQUAL_TEXT(0, e.lost_frames, what.c_str());
      } else {
        // Frames lost = the ones dropped or corrupted (the counter jumps over
        // them, or a resynchronisation counts the gap), plus stuck frames only
        // inside a gap of more than 100 ms; a stuck frame itself is a counter
        // failure.
        const double expect_lost =
            r.dropped[f] + (r.rejected_on_purpose[f] - stuck[f]) + stuck_lost[f];
        CHECK_TEXT(std::fabs(expect_lost - e.lost_frames) <= 1.0,
                   (what + ": lost " + std::to_string(e.lost_frames) + ", expected " +
                    std::to_string(expect_lost)).c_str());
      }
      CHECK_TEXT(e.counter_failures >= stuck[f], what.c_str());
      if (name == "fault_stuck_counter" && f == static_cast<std::size_t>(SensorFrame::Steering)) {
        // 50 ms stuck: five counter failures, the counter resumes by +1, nothing lost.
        LONGS_EQUAL_TEXT(5, e.counter_failures, what.c_str());
        LONGS_EQUAL_TEXT(0, e.lost_frames, what.c_str());
      }
      if (name == "fault_stuck_counter" && f == static_cast<std::size_t>(SensorFrame::Imu)) {
        // 300 ms stuck: about 30 counter failures, and the 300 ms gap resynchronises
        // (lost = round(gap / 10 ms) - 1, the stuck frames).
        CHECK_TEXT(e.counter_failures >= 29 && e.counter_failures <= 31, what.c_str());
        CHECK_TEXT(e.lost_frames >= 29 && e.lost_frames <= 31, what.c_str());
      }
      const double expected_frames = sc.duration_s * 100.0 - r.dropped[f];
      DOUBLES_EQUAL(expected_frames, e.accepted + rejected[f], 1.0);
    }
    // Fault scenarios inject what their names say, clean ones nothing.
    std::uint32_t injected = 0;
    for (auto n : r.rejected_on_purpose) injected += n;
    if (name.rfind("fault_bad", 0) == 0 || name == "fault_stuck_counter") {
      CHECK_TEXT(injected > 0, name.c_str());
    } else {
      LONGS_EQUAL_TEXT(0, injected, name.c_str());
    }
  }
}

// The key scenarios put the vehicle where the evaluation (docs/results.md) needs it;
// the numbers are the truth's (docs/simulator.md, "Scenarios").
TEST(sim_scenarios, key_scenarios_reach_the_operating_points_the_evaluation_needs) {
  constexpr double kG = 9.80665;
  {  // Lane change at 80 km/h: peak a_y about 7 m/s^2, into the nonlinear region.
    const SimResult r = simulate_ok(load("fig4_lane_change"));
    double ay = 0.0;
    for (const auto& row : r.truth) {
      ay = std::max(ay, std::fabs(row.lat_accel));
      DOUBLES_EQUAL(80.0 / 3.6, row.vx, 1.0 / 3.6);
    }
    CHECK(ay > 6.5 && ay < 7.5);
  }
  {  // Constant 3 deg road-wheel angle, 40 -> 130 km/h on mu 1.0. The understeering
     // default vehicle approaches the a_y limit of that angle: a_y/(mu g) passes
     // 0.4 (nonlinear region) near 60 km/h, is about 0.57 at 100 km/h (front axle
     // at about 64 % of its friction) and ends near 0.61, still rising by < 5 %
     // over the last 4 s. It does not saturate the tires: with a 3 deg steer the
     // front slip angle stays below 6 deg, the brush tire's peak is far beyond.
    const SimResult r = simulate_ok(load("fig5_const_steer_accel"));
    double t_nonlinear = -1.0;
    double ay_100 = 0.0, uf_100 = 0.0;
    for (const auto& row : r.truth) {
      if (t_nonlinear < 0.0 && row.lat_accel >= 0.4 * row.mu * kG) t_nonlinear = seconds(row);
      if (ay_100 == 0.0 && row.vx >= 100.0 / 3.6) {
        ay_100 = row.lat_accel / (row.mu * kG);
        uf_100 = axle_utilisation(r, row, true);
        CHECK(uf_100 > axle_utilisation(r, row, false));  // understeer: the front works harder
      }
    }
    const TruthRow& end = r.truth.back();
    const TruthRow& before = row_at(r.truth, seconds(end) - 4.0);
    CHECK(end.vx > 125.0 / 3.6);
    CHECK(t_nonlinear > 7.0 && t_nonlinear < 11.0);
    CHECK(ay_100 > 0.54 && ay_100 < 0.60);
    CHECK(uf_100 > 0.60 && uf_100 < 0.68);
    CHECK(end.lat_accel > before.lat_accel && end.lat_accel < 1.05 * before.lat_accel);
    CHECK(std::fabs(end.alpha_f) < 6.0 * M_PI / 180.0);
  }
  {  // The same on mu 0.5 (after a traction phase): the front axle near saturation.
    const SimResult r = simulate_ok(load("fig5_const_steer_accel_mu05"));
    double uf = 0.0;
    for (const auto& row : r.truth) uf = std::max(uf, axle_utilisation(r, row, true));
    CHECK(uf > 0.85);
  }
  {  // Sine with dwell at 80 km/h: beta of several degrees.
    const SimResult r = simulate_ok(load("sine_dwell_80kmh"));
    double beta = 0.0;
    for (const auto& row : r.truth) beta = std::max(beta, std::fabs(row.beta));
    CHECK(beta > 4.0 * M_PI / 180.0);
  }
  for (const char* name : {"fig8_steer90_40kmh", "fig9_steer90_60kmh"}) {
    // 90 deg at the steering wheel at 40 and 60 km/h.
    const SimResult r = simulate_ok(load(name));
    const double kmh = std::string(name).find("40kmh") != std::string::npos ? 40.0 : 60.0;
    double swa = 0.0;
    for (const auto& row : r.truth) {
      swa = std::max(swa, std::fabs(row.steering_wheel_angle));
      DOUBLES_EQUAL_TEXT(kmh / 3.6, row.vx, 1.5 / 3.6, name);
    }
    DOUBLES_EQUAL_TEXT(M_PI / 2.0, swa, 1e-6, name);
  }
  for (const char* name : {"mu_traction_03", "mu_traction_05", "mu_traction_08", "mu_traction_08_mf"}) {
    // A straight traction phase using at least 50 % of the available friction
    // (a_x >= 0.5 mu g, each axle >= 50 % utilised) for at least 2.5 s.
    const SimResult r = simulate_ok(load(name), 1, 1);
    double t_on = -1.0, t_off = -1.0;
    double uf = 0.0, ur = 0.0;
    std::size_t n = 0;
    for (const auto& row : r.truth) {
      if (row.long_accel < 0.5 * row.mu * kG) continue;
      if (t_on < 0.0) t_on = seconds(row);
      t_off = seconds(row);
      uf += axle_utilisation(r, row, true);
      ur += axle_utilisation(r, row, false);
      ++n;
      CHECK_TEXT(std::fabs(row.lat_accel) < 0.05, name);
    }
    CHECK_TEXT(n > 0, name);
    DOUBLES_EQUAL_TEXT(2.0, t_on, 0.05, name);
    CHECK_TEXT(t_off - t_on > 2.5, name);
    CHECK_TEXT(uf / static_cast<double>(n) > 0.5 && ur / static_cast<double>(n) > 0.5, name);
  }
}

TEST(sim_scenarios, same_seed_same_bytes_other_seed_other_noise) {
  const Scenario sc = load("fig4_lane_change");
  const SimResult a = simulate_ok(sc, 1, 1);
  const SimResult b = simulate_ok(sc, 1, 1);
  const SimResult c = simulate_ok(sc, 2, 1);
  const std::string la = log_text(a);
  CHECK(la == log_text(b));
  CHECK(truth_text(a) == truth_text(b));
  CHECK(la != log_text(c));
  // The truth does not depend on the sensor noise.
  CHECK(truth_text(a) == truth_text(c));
}

TEST(sim_scenarios, each_sender_keeps_its_own_jittered_10ms_schedule) {
  const SimResult r = simulate_ok(load("fig4_lane_change"));
  std::map<int, std::vector<std::uint64_t>> times;
  for (const auto& m : r.messages) times[static_cast<int>(m.frame)].push_back(m.time_us);
  std::vector<std::uint64_t> phases;
  for (const auto& [f, ts] : times) {
    CHECK(ts.size() > 900);
    bool jitter_seen = false;
    for (std::size_t i = 1; i < ts.size(); ++i) {
      const std::uint64_t d = ts[i] - ts[i - 1];
      CHECK(d >= 9400 && d <= 10600);
      if (d != 10000) jitter_seen = true;
      // Drift-free: each send time is within 0.3 ms of its nominal slot.
      const std::int64_t off = static_cast<std::int64_t>(ts[i] % 10000) -
                               static_cast<std::int64_t>(ts[0] % 10000);
      const std::int64_t wrapped = ((off + 15000) % 10000) - 5000;
      CHECK(std::llabs(wrapped) <= 600);
    }
    CHECK(jitter_seen);
    phases.push_back(ts[0]);
  }
  std::sort(phases.begin(), phases.end());
  CHECK(std::adjacent_find(phases.begin(), phases.end()) == phases.end());  // distinct phases
}

TEST(sim_scenarios, counters_advance_and_faults_act_on_the_frames) {
  // Counters +1 per transmission, 15 wraps to 0.
  const SimResult clean = simulate_ok(load("fig4_lane_change"));
  std::map<int, int> last;
  for (const auto& m : clean.messages) {
    const int f = static_cast<int>(m.frame);
    if (last.count(f)) LONGS_EQUAL((last[f] + 1) % 16, m.counter);
    last[f] = m.counter;
  }
  // Gyro bias: the decoded yaw rate is the truth plus 0.01 rad/s.
  const SimResult biased = simulate_ok(load("fault_gyro_bias"), 1, 1);
  double sum = 0.0;
  int n = 0;
  for (const auto& m : biased.messages) {
    if (m.frame != SensorFrame::Imu || m.time_us < 500000 || m.time_us > 1500000) continue;
    sum += m.values[0];
    ++n;
  }
  DOUBLES_EQUAL(0.01, sum / n, 0.0005);  // standing still: only bias and noise
  // Valid bits cleared for the yaw rate between 3.0 and 3.2 s, the frames still sent.
  const SimResult inval = simulate_ok(load("fault_valid_cleared"));
  int cleared = 0;
  for (const auto& m : inval.messages) {
    if (m.frame != SensorFrame::Imu) continue;
    const bool inside = m.time_us >= 3000000 && m.time_us < 3200000;
    CHECK_EQUAL(!inside, m.valid[0]);
    CHECK(m.valid[1]);
    if (inside) {
      ++cleared;
      proto::ImuSignals s;
      CHECK(proto::unpack_imu(to_can_frame(m), s));
      CHECK_FALSE(s.yaw_rate_valid);
      CHECK(s.lat_accel_valid);
    }
  }
  CHECK(cleared >= 19 && cleared <= 21);
  // Dropout: no IMU frame between 3.0 and 3.12 s.
  const SimResult drop = simulate_ok(load("fault_dropout"));
  for (const auto& m : drop.messages) {
    if (m.frame == SensorFrame::Imu) CHECK(m.time_us < 3000000 || m.time_us >= 3120000);
  }
  CHECK(drop.dropped[0] >= 11 && drop.dropped[0] <= 13);
  // Stuck counter: the IMU repeats one value for 300 ms.
  const SimResult stuck = simulate_ok(load("fault_stuck_counter"));
  CHECK(stuck.rejected_on_purpose[0] >= 29 && stuck.rejected_on_purpose[0] <= 31);
}

TEST(sim_scenarios, truth_csv_has_the_interface_columns_on_the_log_clock) {
  const SimResult r = simulate_ok(load("fig8_steer90_40kmh"), 1, 1);
  const std::string csv = truth_text(r);
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* col : {"t", "beta", "mu", "vx", "vy", "yaw_rate", "lat_accel", "long_accel",
                          "steering_wheel_angle", "road_wheel_angle", "alpha_f", "alpha_r", "fy_f",
                          "fy_r", "fx_f", "fx_r", "N", "slip_fl", "slip_rr", "fz_fl", "fz_rr"}) {
    const std::string c = col;
    CHECK_TEXT(("," + header + ",").find("," + c + ",") != std::string::npos, col);
  }
  CHECK(header.rfind("t,", 0) == 0);
  // 1 ms rows from the log's epoch, 6 decimals.
  const std::string second = csv.substr(csv.find('\n') + 1, 40);
  CHECK(second.rfind("1700000000.000000,", 0) == 0);
  const auto third_pos = csv.find('\n', csv.find('\n') + 1) + 1;
  CHECK(csv.compare(third_pos, 18, "1700000000.001000,") == 0);
  LONGS_EQUAL(12001, r.truth.size());
  // beta = atan2(vy, vx); steering at the road wheel through the ratio.
  const TruthRow& row = r.truth[5000];
  DOUBLES_EQUAL(std::atan2(row.vy, row.vx), row.beta, 1e-12);
  DOUBLES_EQUAL(row.steering_wheel_angle / 15.0, row.road_wheel_angle, 1e-9);
  DOUBLES_EQUAL(90.0 * M_PI / 180.0, row.steering_wheel_angle, 1e-9);
}

TEST(sim_scenarios, loader_refuses_bad_files_naming_file_key_and_reason) {
  const std::string dir = std::string(BETAMU_BINARY_DIR) + "/test_sim_scenarios";
  std::system(("mkdir -p " + dir).c_str());
  struct Case {
    const char* text;
    const char* expect;  // substring of the error after "FILE: "
  };
  const Case cases[] = {
      {"[scenario]\nduration = 5\nbogus = 1\n", "scenario.bogus: unknown key"},
      {"[scenario]\nduration = \"long\"\n", "scenario.duration: expected a number"},
      {"[scenario]\nduration = 0\n", "scenario.duration: out of range"},
      {"[road]\nmu = 3.0\n", "road.mu: out of range"},
      {"[steering]\nunit = \"grad\"\n", "steering.unit: unknown unit"},
      {"[[steering.segments]]\ntype = \"wiggle\"\n", "steering.segments[0].type: unknown segment type"},
      {"[[steering.segments]]\ntype = \"sine\"\namplitude = 1\n", "steering.segments[0].frequency: missing"},
      {"[[steering.segments]]\ntype = \"step\"\nvalue = 1\nfrequency = 2\n",
       "steering.segments[0].frequency: unknown key"},
      {"[truth.tire]\nmu_default = 0.5\n", "truth.tire.mu_default: not a vehicle-file value"},
      {"[truth.vehicle]\nmass = -3\n", "truth.vehicle.mass: out of range"},
      {"[[faults]]\ntype = \"dropout\"\nframe = \"radar\"\nstart = 1\nend = 2\n",
       "faults[0].frame: unknown frame"},
      {"[[faults]]\ntype = \"bias\"\nsignal = \"yaw_rate\"\n", "faults[0].value: missing"},
      {"[drive]\nmode = \"speed\"\n", "drive.speed: mode \"speed\" needs a speed profile"},
      {"[sensors.gyro]\nnoise = 1\n", "sensors.gyro: unknown sensor signal"},
      {"base = \"no_such_scenario\"\n", "no_such_scenario.toml: cannot read file"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string path = dir + "/bad" + std::to_string(i++) + ".toml";
    std::ofstream(path) << c.text;
    Scenario sc;
    std::string error;
    CHECK_FALSE_TEXT(load_scenario(path, sc, error), c.text);
    CHECK_TEXT(error.find(c.expect) != std::string::npos, (error + " | wanted: " + c.expect).c_str());
    CHECK_TEXT(error.find(".toml") != std::string::npos, error.c_str());
  }
  // A syntax error names the line.
  const std::string path = dir + "/syntax.toml";
  std::ofstream(path) << "[scenario]\nduration = = 3\n";
  Scenario sc;
  std::string error;
  CHECK_FALSE(load_scenario(path, sc, error));
  CHECK_TEXT(error.find("syntax.toml:2:") != std::string::npos, error.c_str());
  // A derived scenario inherits and overrides.
  const Scenario mf = load("fig4_lane_change_mf");
  CHECK(mf.tire.model == TireModel::MagicFormula);
  DOUBLES_EQUAL(10.0, mf.duration_s, 0.0);
  LONGS_EQUAL(1, mf.steering_rad.segments.size());
  CHECK(load("fig4_lane_change").tire.model == TireModel::Brush);
}
