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

#include "betamu/params.hpp"
#include "betamu/protocol/can_matrix.hpp"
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

/// Parses candump -L lines "(sec.usec) iface ID#HEX" (test-side reader).
std::vector<Decoded> parse_log(const std::string& text, std::string& iface) {
  std::vector<Decoded> out;
  std::istringstream is(text);
  std::string line;
  while (std::getline(is, line)) {
    unsigned long long sec = 0, usec = 0;
    char ifname[32] = {};
    char rest[64] = {};
    if (std::sscanf(line.c_str(), "(%llu.%6llu) %31s %63s", &sec, &usec, ifname, rest) != 4) {
      FAIL(("unparsable log line: " + line).c_str());
    }
    iface = ifname;
    Decoded d;
    d.time_us = sec * 1000000ull + usec;
    const std::string r = rest;
    const auto hash = r.find('#');
    CHECK(hash != std::string::npos);
    d.frame.id = static_cast<std::uint32_t>(std::strtoul(r.substr(0, hash).c_str(), nullptr, 16));
    const std::string hex = r.substr(hash + 1);
    CHECK(hex.size() % 2 == 0);
    d.frame.len = static_cast<std::uint8_t>(hex.size() / 2);
    for (std::size_t i = 0; i < d.frame.len; ++i) {
      d.frame.data[i] =
          static_cast<std::uint8_t>(std::strtoul(hex.substr(2 * i, 2).c_str(), nullptr, 16));
    }
    out.push_back(d);
  }
  return out;
}

/// The matrix's receive rules (can-matrix.md), as a reference on the test side.
struct RxRef {
  struct Entry {
    bool seen = false;
    std::uint8_t last = 0;
    std::uint64_t last_us = 0;
    std::uint32_t accepted = 0;
    std::uint32_t rejected = 0;
    std::uint32_t lost = 0;
  };
  std::map<std::uint32_t, Entry> e;
  void check(const Decoded& d) {
    Entry& en = e[d.frame.id];
    const bool ok_len = d.frame.len == 8;
    const bool ok_crc = ok_len && proto::frame_crc(d.frame.id, d.frame.data) == d.frame.data[7];
    const std::uint8_t c = static_cast<std::uint8_t>(d.frame.data[6] & 0x0F);
    if (!ok_len || !ok_crc || (en.seen && c == en.last)) {
      ++en.rejected;
      return;
    }
    if (en.seen) {
      const std::uint64_t gap = d.time_us - en.last_us;
      if (gap > 100000) {
        en.lost += static_cast<std::uint32_t>(std::llround(gap / 10000.0)) - 1u;
      } else {
        en.lost += static_cast<std::uint32_t>((c - en.last) & 0x0F) - 1u;
      }
    }
    en.seen = true;
    en.last = c;
    en.last_us = d.time_us;
    ++en.accepted;
  }
};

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
        "fault_valid_cleared", "mu_traction_03", "mu_traction_05", "mu_traction_08"}) {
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
    RxRef rx;
    std::uint64_t last_us = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const Decoded& d = frames[i];
      CHECK_TEXT(d.time_us >= last_us, name.c_str());  // time-ordered log
      last_us = d.time_us;
      CHECK(d.time_us - kEpochUs == r.messages[i].time_us);
      rx.check(d);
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
      const auto it = rx.e.find(kIds[f]);
      if (!r.sent[f]) {
        CHECK_TEXT(it == rx.e.end(), name.c_str());
        continue;
      }
      CHECK_TEXT(it != rx.e.end(), name.c_str());
      const std::string what = name + " " + frame_name(static_cast<SensorFrame>(f));
      LONGS_EQUAL_TEXT(r.rejected_on_purpose[f], it->second.rejected, what.c_str());
      if (!has_fault(sc, FaultType::Dropout) && !has_fault(sc, FaultType::BadCrc) &&
          !has_fault(sc, FaultType::BadDlc) && !has_fault(sc, FaultType::StuckCounter)) {
        LONGS_EQUAL_TEXT(0, it->second.lost, what.c_str());
      }
      const double expected_frames = sc.duration_s * 100.0 - r.dropped[f];
      DOUBLES_EQUAL(expected_frames, it->second.accepted + it->second.rejected, 1.0);
    }
    // Fault scenarios inject what their names say, clean ones nothing.
    std::uint32_t rejected = 0;
    for (auto n : r.rejected_on_purpose) rejected += n;
    if (name.rfind("fault_bad", 0) == 0 || name == "fault_stuck_counter") {
      CHECK_TEXT(rejected > 0, name.c_str());
    } else {
      LONGS_EQUAL_TEXT(0, rejected, name.c_str());
    }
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
