// Tests of betamu-replay (tools/replay): the virtual clock and delivery rule,
// the published frames and the CSV, and the bad-input contract of
// betamu-replay (docs/control-task.md: exit 2, "FILE:LINE: reason", nothing written
// that looks like a result). The program is run as a process.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "betamu/canlog/candump_log.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/replay/decode.hpp"
#include "betamu/replay/replay.hpp"

#include <CppUTest/TestHarness.h>

namespace protocol = betamu::protocol;
using betamu::canlog::LogRecord;

namespace {

const std::string kBin = std::string(BETAMU_BINARY_DIR) + "/bin/betamu-replay";
const std::string kTmp = std::string(BETAMU_BINARY_DIR) + "/tests/replay-tmp";

struct Run {
  int status = -1;
  std::string out;
  std::string err;
};

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool exists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

Run run_replay_cli(const std::string& args) {
  ::mkdir(kTmp.c_str(), 0755);
  const std::string out = kTmp + "/stdout.txt";
  const std::string err = kTmp + "/stderr.txt";
  const std::string cmd = kBin + " " + args + " >" + out + " 2>" + err;
  Run r;
  const int s = std::system(cmd.c_str());
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

void write_file(const std::string& path, const std::string& text) {
  ::mkdir(kTmp.c_str(), 0755);
  std::ofstream f(path);
  f << text;
}

/// A good log: every input frame every 10 ms for `ms` ms from t0, 2 ms phase.
std::vector<LogRecord> good_log(std::uint64_t t0, unsigned ms) {
  std::vector<LogRecord> log;
  std::uint8_t c = 0;
  for (unsigned k = 0; k * 10 < ms; ++k) {
    c = protocol::next_counter(c);
    LogRecord r;
    r.iface = "vcan7";
    r.time_us = t0 + k * 10000u + 2000u;
    protocol::ImuSignals imu;
    imu.yaw_rate_radps = 0.1f;
    imu.lat_accel_mps2 = 2.0f;
    imu.yaw_rate_valid = imu.lat_accel_valid = imu.long_accel_valid = true;
    protocol::pack_imu(imu, c, r.frame);
    log.push_back(r);
    protocol::pack_steering(protocol::SteeringSignals{0.3f, 0.0f, true}, c, r.frame);
    log.push_back(r);
    protocol::WheelSpeedSignals ws{71.4f, 71.4f, true, true};
    protocol::pack_wheel_speed(protocol::kIdWheelSpeedFront, ws, c, r.frame);
    log.push_back(r);
    protocol::pack_wheel_speed(protocol::kIdWheelSpeedRear, ws, c, r.frame);
    log.push_back(r);
    protocol::MotorCurrentSignals mc{10.0f, 10.0f, true, true};
    protocol::pack_motor_current(protocol::kIdMotorCurrentFront, mc, c, r.frame);
    log.push_back(r);
    protocol::pack_motor_current(protocol::kIdMotorCurrentRear, mc, c, r.frame);
    log.push_back(r);
  }
  return log;
}

std::string log_text(const std::vector<LogRecord>& log) {
  std::string s;
  for (const auto& r : log) s += betamu::canlog::format_line(r) + "\n";
  return s;
}

std::size_t count_lines(const std::string& s) {
  std::size_t n = 0;
  for (char ch : s) n += (ch == '\n');
  return n;
}

/// The published frames grouped by tick (one group per time stamp, in order).
std::vector<std::vector<LogRecord>> by_tick(const std::vector<LogRecord>& sent) {
  std::vector<std::vector<LogRecord>> out;
  for (const LogRecord& r : sent) {
    if (out.empty() || out.back().front().time_us != r.time_us) out.emplace_back();
    out.back().push_back(r);
  }
  return out;
}

/// True when the tick's frames are 0x200, 0x201, 0x203 in that order, then
/// 0x202 exactly when `info` (BETAMU_INFO's ticks: the first, then once a second).
bool tick_frames_are(const std::vector<LogRecord>& tick, bool info) {
  const std::uint32_t want[4] = {protocol::kIdBetaMu, protocol::kIdObserverState,
                                 protocol::kIdFrictionDetail, protocol::kIdBetamuInfo};
  if (tick.size() != (info ? 4u : 3u)) return false;
  for (std::size_t i = 0; i < tick.size(); ++i) {
    if (tick[i].frame.id != want[i]) return false;
  }
  return true;
}

}  // namespace

TEST_GROUP(replay_lib){};

TEST(replay_lib, ticks_on_the_virtual_clock_and_frames_before_each_tick) {
  const std::uint64_t t0 = 1700000000000000ull;
  std::vector<LogRecord> log = good_log(t0, 1000);  // frames at t0+2ms .. t0+992ms
  betamu::replay::ReplayOptions opt;
  betamu::replay::ReplayResult res;
  std::string err;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, res, err));
  // t0 = first frame (t0 + 2 ms); last frame t0 + 992 ms: ticks at t0+2ms+k*10ms
  // while <= t0+992ms: k = 0..99.
  UNSIGNED_LONGS_EQUAL(100, res.ticks.size());
  // Three frames per tick, and BETAMU_INFO after them on the first tick.
  UNSIGNED_LONGS_EQUAL(301, res.sent.size());
  const auto ticks = by_tick(res.sent);
  UNSIGNED_LONGS_EQUAL(100, ticks.size());
  for (std::size_t k = 0; k < res.ticks.size(); ++k) {
    const std::uint64_t t = t0 + 2000u + k * 10000u;
    UNSIGNED_LONGS_EQUAL(t, res.ticks[k].time_us);
    for (const LogRecord& f : ticks[k]) {
      UNSIGNED_LONGS_EQUAL(t, f.time_us);
      STRCMP_EQUAL("vcan7", f.iface.c_str());
    }
    CHECK_TEXT(tick_frames_are(ticks[k], k == 0), std::to_string(k).c_str());
    // Frames stamped exactly at the tick's time are delivered before it: every
    // tick sees its own slot's frames, age 0.
    UNSIGNED_LONGS_EQUAL(0, res.ticks[k].report.frame_age_us[0]);
  }
  UNSIGNED_LONGS_EQUAL(600, res.delivered);
  UNSIGNED_LONGS_EQUAL(100, res.stats.accepted[0]);
  // Every input present from tick 0: no fault at any tick.
  for (const auto& t : res.ticks) UNSIGNED_LONGS_EQUAL(0, t.report.observer_state.fault_code);
  DOUBLES_EQUAL(0.02, res.ticks.back().report.inputs.road_wheel_angle_rad, 1e-6);
}

// The estimator's diagnostics (BETAMU_ESTIMATOR_DIAGNOSTICS, estimator.hpp)
// are the CSV's last columns, each once, in declaration order, with the
// tick's values; the two a frame also publishes (mu_lower_bound,
// cornering_scale) keep their one column among the published ones.
TEST(replay_lib, csv_ends_with_each_diagnostic_once_with_its_value) {
  std::vector<LogRecord> log = good_log(1700000000000000ull, 500);
  betamu::replay::ReplayOptions opt;
  betamu::replay::ReplayResult res;
  std::string err;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, res, err));
  auto split = [](const std::string& line) {
    std::vector<std::string> f;
    std::istringstream in(line);
    std::string x;
    while (std::getline(in, x, ',')) f.push_back(x);
    return f;
  };
  const std::vector<std::string> header = split(betamu::replay::csv_header());
  const betamu::replay::ReplayTick& tick = res.ticks.back();
  const std::vector<std::string> row = split(betamu::replay::csv_row(tick));
  UNSIGNED_LONGS_EQUAL(header.size(), row.size());
  const char* diag[] = {"beta_kinematic_rad", "cp_front_n_per_rad", "cp_rear_n_per_rad",
                        "gain_k_11", "gain_k_12", "gain_k_21", "gain_k_22", "gain_coupling",
                        "ay_residual_mps2", "mu_longitudinal", "yaw_rate_offset_radps",
                        "lat_accel_offset_mps2", "long_accel_offset_mps2",
                        "mu_longitudinal_active", "mu_lateral_active", "wheels_slipping",
                        "mu_lateral", "mu_lateral_sigma"};
  const std::size_t n = sizeof diag / sizeof diag[0];
  CHECK(header.size() > n);
  for (std::size_t i = 0; i < n; ++i) {
    STRCMP_EQUAL(diag[i], header[header.size() - n + i].c_str());
  }
  for (const char* once : {"mu_lower_bound", "cornering_scale", "gain_coupling"}) {
    LONGS_EQUAL(1, std::count(header.begin(), header.end(), std::string(once)));
  }
  const betamu::core::EstimatorOutputs& o = tick.report.outputs;
  const float expect[] = {o.beta_kinematic_rad, o.cp_front_n_per_rad, o.cp_rear_n_per_rad,
                          o.gain_k[0][0], o.gain_k[0][1], o.gain_k[1][0], o.gain_k[1][1],
                          o.gain_coupling, o.ay_residual_mps2, o.mu_longitudinal,
                          o.yaw_rate_offset_radps, o.lat_accel_offset_mps2,
                          o.long_accel_offset_mps2, o.mu_longitudinal_active ? 1.0f : 0.0f,
                          o.mu_lateral_active ? 1.0f : 0.0f, o.wheels_slipping ? 1.0f : 0.0f,
                          o.mu_lateral, o.mu_lateral_sigma};
  for (std::size_t i = 0; i < n; ++i) {
    const double v = std::strtod(row[row.size() - n + i].c_str(), nullptr);
    DOUBLES_EQUAL(expect[i], v, 1e-6 * (1.0 + std::fabs(static_cast<double>(expect[i]))));
  }
  CHECK(o.cp_front_n_per_rad > 1000.0f);  // the observer ran: the values are not all 0
}

// active_codes: every FaultCode active at the tick (StatusDecision), the
// column after the published ones. Without the STEERING frame code 2
// (SteeringMissing) is active at every tick.
TEST(replay_lib, csv_logs_the_active_codes) {
  std::vector<LogRecord> log;
  for (const LogRecord& r : good_log(1000000, 300)) {
    if (r.frame.id != protocol::kIdSteering) log.push_back(r);
  }
  betamu::replay::ReplayOptions opt;
  betamu::replay::ReplayResult res;
  std::string err;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, res, err));
  std::vector<std::string> header;
  {
    std::istringstream in(betamu::replay::csv_header());
    std::string x;
    while (std::getline(in, x, ',')) header.push_back(x);
  }
  const auto col = std::find(header.begin(), header.end(), std::string("active_codes")) - header.begin();
  CHECK(static_cast<std::size_t>(col) < header.size());
  CHECK(!res.ticks.empty());
  for (const betamu::replay::ReplayTick& tick : res.ticks) {
    std::istringstream in(betamu::replay::csv_row(tick));
    std::string x;
    for (long i = 0; i <= col; ++i) std::getline(in, x, ',');
    UNSIGNED_LONGS_EQUAL(tick.report.decision.active_codes, std::strtoul(x.c_str(), nullptr, 10));
    CHECK((tick.report.decision.active_codes & (1u << 2)) != 0u);
  }
}

TEST(replay_lib, period_from_the_options) {
  const std::uint64_t t0 = 1000000;
  std::vector<LogRecord> log = good_log(t0, 500);
  betamu::replay::ReplayOptions opt;
  opt.params.observer.period_ms = 20;
  betamu::replay::ReplayResult a;
  std::string err;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, a, err));
  UNSIGNED_LONGS_EQUAL(25, a.ticks.size());  // 2..492 ms in 20 ms steps: k = 0..24
  UNSIGNED_LONGS_EQUAL(0, a.late_frames);
}

// The replay streams the log in file order (it no longer sorts it): a frame
// stamped earlier than one before it is delivered with the frames around it,
// and the control task takes its receive time as the previous frame's, as for
// any late frame (docs/control-task.md, "One tick"). Frames of one stamp in
// another order change nothing.
TEST(replay_lib, frames_in_file_order_and_a_late_frame_is_received_with_the_next_tick) {
  const std::uint64_t t0 = 1000000;
  const std::vector<LogRecord> log = good_log(t0, 1000);  // 6 frames per period, t0+2 ms + k*10 ms
  betamu::replay::ReplayOptions opt;
  std::string err;
  betamu::replay::ReplayResult a;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, a, err));
  // Each period's six frames (one stamp) reversed: the same outputs.
  std::vector<LogRecord> shuffled = log;
  for (std::size_t k = 0; k + 6 <= shuffled.size(); k += 6) {
    std::reverse(shuffled.begin() + static_cast<long>(k), shuffled.begin() + static_cast<long>(k + 6));
  }
  betamu::replay::ReplayResult b;
  CHECK_TRUE(betamu::replay::run_replay(shuffled, opt, b, err));
  UNSIGNED_LONGS_EQUAL(a.sent.size(), b.sent.size());
  for (std::size_t i = 0; i < a.sent.size(); ++i) {
    MEMCMP_EQUAL(a.sent[i].frame.data, b.sent[i].frame.data, 8);
  }
  UNSIGNED_LONGS_EQUAL(0, b.late_frames);
  // STEERING of period 50 (stamped t0 + 502 ms) moved behind the IMU frame of
  // period 51 (t0 + 512 ms): late by 10 ms.
  std::vector<LogRecord> late = log;
  const std::size_t steer50 = 6 * 50 + 1;
  const std::size_t imu51 = 6 * 51;
  CHECK_EQUAL(protocol::kIdSteering, late[steer50].frame.id);
  CHECK_EQUAL(protocol::kIdImu, late[imu51].frame.id);
  const LogRecord moved = late[steer50];
  late.erase(late.begin() + static_cast<long>(steer50));
  late.insert(late.begin() + static_cast<long>(imu51), moved);  // imu51 moved one place up
  betamu::replay::ReplayResult c;
  CHECK_TRUE(betamu::replay::run_replay(late, opt, c, err));
  UNSIGNED_LONGS_EQUAL(1, c.late_frames);
  UNSIGNED_LONGS_EQUAL(a.ticks.size(), c.ticks.size());  // the same grid: 100 ticks
  const auto steering = static_cast<std::size_t>(protocol::RxMsg::Steering);
  // Up to tick 49 nothing differs.
  for (std::size_t i = 0; i < 3 * 50; ++i) MEMCMP_EQUAL(a.sent[i].frame.data, c.sent[i].frame.data, 8);
  // Tick 50 (t0 + 502 ms) has not seen it: its last STEERING is period 49's, 10 ms old.
  UNSIGNED_LONGS_EQUAL(0, a.ticks[50].report.frame_age_us[steering]);
  UNSIGNED_LONGS_EQUAL(10000, c.ticks[50].report.frame_age_us[steering]);
  // Tick 51 received it (at the IMU frame's time, t0 + 512 ms) and then period 51's: age 0,
  // every frame accepted, none rejected.
  UNSIGNED_LONGS_EQUAL(0, c.ticks[51].report.frame_age_us[steering]);
  UNSIGNED_LONGS_EQUAL(a.stats.accepted[steering], c.stats.accepted[steering]);
  UNSIGNED_LONGS_EQUAL(100, c.stats.accepted[steering]);
  for (const auto& t : c.ticks) UNSIGNED_LONGS_EQUAL(0, t.report.observer_state.fault_code);
}

TEST(replay_lib, decoder_reads_back_the_published_ticks) {
  std::vector<LogRecord> log = good_log(5000000, 300);
  betamu::replay::ReplayOptions opt;
  betamu::replay::ReplayResult res;
  std::string err;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, res, err));
  std::vector<betamu::replay::PublishedTick> ticks;
  betamu::replay::DecodeStats st;
  betamu::replay::decode_published(res.sent, ticks, st);
  UNSIGNED_LONGS_EQUAL(res.ticks.size(), ticks.size());
  UNSIGNED_LONGS_EQUAL(0, st.bad_crc);
  UNSIGNED_LONGS_EQUAL(0, st.repeated_counters);
  UNSIGNED_LONGS_EQUAL(0, st.skipped_counters);
  UNSIGNED_LONGS_EQUAL(res.ticks.size(), st.friction_detail_frames);
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    CHECK_TRUE(ticks[k].has_observer_state);
    CHECK_TRUE(ticks[k].has_friction_detail);
    CHECK_TRUE(ticks[k].complete);
    CHECK_TRUE(ticks[k].crc_ok);
    UNSIGNED_LONGS_EQUAL(k % 16, ticks[k].counter_beta_mu);
    UNSIGNED_LONGS_EQUAL(k % 16, ticks[k].counter_friction_detail);
    UNSIGNED_LONGS_EQUAL(res.ticks[k].report.observer_state.fault_code,
                         ticks[k].observer_state.fault_code);
    const auto& want = res.ticks[k].report.friction_detail;
    const auto& got = ticks[k].friction_detail;
    DOUBLES_EQUAL(want.mu_lower_bound, got.mu_lower_bound, 0.5001e-3);
    DOUBLES_EQUAL(want.mu_uncertainty, got.mu_uncertainty, 0.5001e-3);
    DOUBLES_EQUAL(want.cornering_scale, got.cornering_scale, 0.5001e-3);
    CHECK_EQUAL(want.lower_bound_valid, got.lower_bound_valid);
    CHECK_EQUAL(want.mu_from_longitudinal, got.mu_from_longitudinal);
    CHECK_EQUAL(want.mu_from_lateral, got.mu_from_lateral);
    CHECK_EQUAL(want.mu_held, got.mu_held);
  }
  // The CSV row of a decoded tick: every column of the header filled.
  const std::string header = betamu::replay::decoded_csv_header();
  const std::string row = betamu::replay::decoded_csv_row(ticks.back(), 0);
  UNSIGNED_LONGS_EQUAL(std::count(header.begin(), header.end(), ','),
                       std::count(row.begin(), row.end(), ','));
  CHECK(row.find(",,") == std::string::npos);
  CHECK(row.substr(row.size() - 2) == ",1");  // complete
  // Alignment: the played log's first frame found in a "recording" 3 s later.
  std::vector<LogRecord> rec = log;
  for (auto& r : rec) r.time_us += 3000000u;
  std::int64_t off = 0;
  CHECK_TRUE(betamu::replay::align_offset(log, rec, off));
  LONGS_EQUAL(-3000000, off);
}

// Timestamps are uint64 us (the candump reader takes up to 13 digits of
// seconds, beyond 2^63 us): the decoder prints them exactly, with or without
// an alignment offset, never through a signed or floating type.
TEST(replay_lib, decoded_times_at_and_above_2_to_the_63_us_are_exact) {
  betamu::replay::PublishedTick t;
  auto time_of = [&t](std::uint64_t us, std::int64_t off) {
    t.time_us = us;
    const std::string row = betamu::replay::decoded_csv_row(t, off);
    return row.substr(0, row.find(','));
  };
  STRCMP_EQUAL("9223372036854.775807", time_of(9223372036854775807ull, 0).c_str());
  STRCMP_EQUAL("9223372036854.775808", time_of(9223372036854775808ull, 0).c_str());
  STRCMP_EQUAL("9999999999999.999999", time_of(9999999999999999999ull, 0).c_str());
  STRCMP_EQUAL("18446744073709.551615", time_of(18446744073709551615ull, 0).c_str());
  STRCMP_EQUAL("9223372036857.775808", time_of(9223372036854775808ull, 3000000).c_str());
  STRCMP_EQUAL("9223372036851.775808", time_of(9223372036854775808ull, -3000000).c_str());
  STRCMP_EQUAL("1.500000", time_of(4500000, -3000000).c_str());
  STRCMP_EQUAL("-1.500000", time_of(1500000, -3000000).c_str());  // before the played log began
  // Alignment between logs whose times lie beyond 2^63 us.
  std::vector<LogRecord> played = good_log(9300000000000000000ull, 3);
  std::vector<LogRecord> live = played;
  for (auto& r : live) r.time_us -= 5000000u;
  std::int64_t off = 0;
  CHECK_TRUE(betamu::replay::align_offset(played, live, off));
  LONGS_EQUAL(5000000, off);
}

TEST(replay_lib, empty_log_is_refused) {
  betamu::replay::ReplayOptions opt;
  betamu::replay::ReplayResult res;
  std::string err;
  CHECK_FALSE(betamu::replay::run_replay({}, opt, res, err));
  CHECK(!err.empty());
}

TEST_GROUP(replay_cli){};

TEST(replay_cli, writes_candump_lines_and_the_csv) {
  const std::string log = kTmp + "/good.log";
  write_file(log, "# a comment\n\n" + log_text(good_log(1700000000000000ull, 200)));
  const std::string csv = kTmp + "/good.csv";
  std::remove(csv.c_str());
  const Run r = run_replay_cli("--csv " + csv + " " + log);
  LONGS_EQUAL(0, r.status);
  UNSIGNED_LONGS_EQUAL(61, count_lines(r.out));  // 20 ticks, 3 frames each, BETAMU_INFO at the first
  CHECK(r.out.rfind("(1700000000.002000) vcan7 200#", 0) == 0);
  const std::string c = slurp(csv);
  UNSIGNED_LONGS_EQUAL(21, count_lines(c));
  const std::string header = c.substr(0, c.find('\n'));
  for (const char* col : {"t", "beta", "beta_linear", "mu", "v", "yaw_rate_est", "alpha_f",
                          "alpha_r", "beta_valid", "mu_identified", "degraded",
                          "tire_saturation", "fault_code", "mu_model", "mu_lower_bound",
                          "mu_uncertainty", "lower_bound_valid", "mu_from_longitudinal",
                          "mu_from_lateral", "mu_held", "cornering_scale"}) {
    CHECK_TEXT((std::string(",") + header + ",").find(std::string(",") + col + ",") !=
                   std::string::npos,
               col);
  }
  CHECK(c.find("\n1700000000.002000,") != std::string::npos);
  // Every row has the header's number of fields; the candump output carries
  // 0x200, 0x201, 0x203 for each tick, in that order.
  std::istringstream rows(c);
  std::string line;
  const auto fields = std::count(header.begin(), header.end(), ',');
  while (std::getline(rows, line)) LONGS_EQUAL(fields, std::count(line.begin(), line.end(), ','));
  std::istringstream frames(r.out);
  const char* ids[4] = {" 200#", " 201#", " 203#", " 202#"};
  for (int i = 0; std::getline(frames, line); ++i) {
    const int j = i < 4 ? i : (i - 4) % 3;  // tick 0 carries BETAMU_INFO after its three frames
    CHECK(line.find(ids[j]) != std::string::npos);
  }
}

TEST(replay_cli, output_option_and_period_from_vehicle_file_and_command_line) {
  const std::string log = kTmp + "/good2.log";
  write_file(log, log_text(good_log(2000000, 400)));  // frames 2..392 ms
  std::string veh = slurp(std::string(BETAMU_SOURCE_DIR) + "/config/vehicles/compact-4wm-ev.toml");
  const std::size_t pos = veh.find("\n[observer]");
  CHECK(pos != std::string::npos);
  veh.insert(pos + 11, "\nperiod_ms = 20\n");
  const std::string vpath = kTmp + "/period20.toml";
  write_file(vpath, veh);
  const std::string out = kTmp + "/out.log";
  Run r = run_replay_cli("--vehicle " + vpath + " --output " + out + " " + log);
  LONGS_EQUAL(0, r.status);
  STRCMP_EQUAL("", r.out.c_str());
  UNSIGNED_LONGS_EQUAL(3 * 20 + 1, count_lines(slurp(out)));  // 20 ms: ticks k = 0..19, + BETAMU_INFO
  r = run_replay_cli("--vehicle " + vpath + " --period-ms 5 " + log);
  LONGS_EQUAL(0, r.status);
  UNSIGNED_LONGS_EQUAL(3 * 79 + 1, count_lines(r.out));  // 5 ms: k = 0..78, + BETAMU_INFO
}

// The replay reads its log twice (a checking pass, then the replay): a pipe
// given as the path (a FIFO here, <(zcat x) in a shell) is copied to a
// temporary file first, like standard input, and gives the same output.
TEST(replay_cli, a_fifo_as_the_log_replays_as_the_file_does) {
  const std::string log = kTmp + "/fifo-src.log";
  write_file(log, log_text(good_log(1700000000000000ull, 300)));
  const std::string fifo = kTmp + "/fifo.log";
  std::remove(fifo.c_str());
  CHECK_EQUAL(0, ::mkfifo(fifo.c_str(), 0600));
  const Run direct = run_replay_cli(log);
  LONGS_EQUAL(0, direct.status);
  // The shell runs betamu-replay on the FIFO in the background and feeds it.
  const std::string out = kTmp + "/fifo-stdout.txt";
  const std::string cmd = kBin + " " + fifo + " >" + out + " 2>/dev/null & pid=$!; cat " + log +
                          " >" + fifo + "; wait $pid";
  const int st = std::system(cmd.c_str());
  CHECK_TRUE(WIFEXITED(st));
  LONGS_EQUAL(0, WEXITSTATUS(st));
  CHECK(!direct.out.empty());
  STRCMP_EQUAL(direct.out.c_str(), slurp(out).c_str());
  std::remove(fifo.c_str());
}

TEST(replay_cli, fd_and_error_frames_are_skipped_and_counted) {
  const std::string log = kTmp + "/fd.log";
  write_file(log, log_text(good_log(1000000, 100)) +
                      "(0000000001.095000) vcan7 123##1112233\n"
                      "(0000000001.096000) vcan7 20000004#0000000000000000\n");
  const Run r = run_replay_cli(log);
  LONGS_EQUAL(0, r.status);
  CHECK_TEXT(r.err.find("1 CAN FD") != std::string::npos, r.err.c_str());
  CHECK_TEXT(r.err.find("1 error frame") != std::string::npos, r.err.c_str());
}

namespace {
void check_refused(const Run& r, const std::string& where, const std::string& csv,
                   const std::string& out) {
  LONGS_EQUAL(2, r.status);
  STRCMP_EQUAL("", r.out.c_str());
  CHECK_TEXT(r.err.find(where) != std::string::npos, r.err.c_str());
  CHECK_FALSE(exists(csv));
  CHECK_FALSE(exists(out));
}
}  // namespace

TEST(replay_cli, malformed_line_is_file_line_reason_exit_2_and_no_output) {
  const std::string log = kTmp + "/bad.log";
  std::string text = log_text(good_log(1000000, 100));  // 60 lines
  text += "(0000000001.200000) vcan7 10G#0011\n";        // line 61
  text += log_text(good_log(1300000, 100));
  write_file(log, text);
  const std::string csv = kTmp + "/bad.csv";
  const std::string out = kTmp + "/bad-out.log";
  std::remove(csv.c_str());
  std::remove(out.c_str());
  check_refused(run_replay_cli("--csv " + csv + " --output " + out + " " + log), log + ":61: ", csv, out);
  check_refused(run_replay_cli("--csv " + csv + " " + log), log + ":61: ", csv, out);
}

TEST(replay_cli, missing_file_is_file_reason_exit_2) {
  const std::string csv = kTmp + "/missing.csv";
  const std::string out = kTmp + "/missing-out.log";
  std::remove(csv.c_str());
  std::remove(out.c_str());
  const std::string log = kTmp + "/does-not-exist.log";
  check_refused(run_replay_cli("--csv " + csv + " --output " + out + " " + log), log + ": ", csv, out);
}

TEST(replay_cli, invalid_vehicle_file_is_exit_2_and_no_output) {
  const std::string log = kTmp + "/good3.log";
  write_file(log, log_text(good_log(1000000, 100)));
  std::string veh = slurp(std::string(BETAMU_SOURCE_DIR) + "/config/vehicles/compact-4wm-ev.toml");
  const std::size_t pos = veh.find("mass = 1400.0");
  CHECK(pos != std::string::npos);
  veh.replace(pos, 13, "mass = -5.0");
  const std::string vpath = kTmp + "/bad-vehicle.toml";
  write_file(vpath, veh);
  const std::string csv = kTmp + "/veh.csv";
  const std::string out = kTmp + "/veh-out.log";
  std::remove(csv.c_str());
  std::remove(out.c_str());
  Run r = run_replay_cli("--vehicle " + vpath + " --csv " + csv + " --output " + out + " " + log);
  check_refused(r, vpath + ": ", csv, out);
  CHECK_TEXT(r.err.find("mass") != std::string::npos, r.err.c_str());
  // A missing vehicle file, and a bad --period-ms, likewise.
  check_refused(run_replay_cli("--vehicle " + kTmp + "/nope.toml --csv " + csv + " " + log),
                kTmp + "/nope.toml: ", csv, out);
  check_refused(run_replay_cli("--period-ms 0 --csv " + csv + " " + log), "--period-ms", csv, out);
}

// A log whose clock jumps by a month (two recordings joined): the gap is
// replayed as a restart (docs/control-task.md, betamu-replay). Before the rule
// the replay reserved one tick per period of the jump and aborted with
// std::bad_alloc.
namespace {
constexpr std::uint64_t kDayUs = 86400000000ull;
constexpr std::uint64_t kT0 = 1700000000000000ull;
/// 30 days: one tick per period of it would be 2.6e8 ticks (the reservation
/// alone well beyond this machine's memory).
constexpr std::uint64_t kJumpUs = 30 * kDayUs;

/// The second recording: two seconds of good frames from t0 + 2 ms whose
/// STEERING starts 50 ms after the others (at t0 + 52 ms).
std::vector<LogRecord> second_recording(std::uint64_t t0) {
  std::vector<LogRecord> b;
  for (const LogRecord& r : good_log(t0, 2000)) {
    if (r.frame.id == protocol::kIdSteering && r.time_us < t0 + 52000u) continue;
    b.push_back(r);
  }
  return b;
}

/// Two seconds of good frames, then the second recording `jump_us` later.
std::vector<LogRecord> log_with_jump(std::uint64_t jump_us) {
  std::vector<LogRecord> log = good_log(kT0, 2000);  // frames kT0+2 ms .. kT0+1992 ms
  const std::vector<LogRecord> b = second_recording(kT0 + jump_us);
  log.insert(log.end(), b.begin(), b.end());
  return log;
}
}  // namespace

TEST(replay_lib, a_gap_of_days_is_a_restart_without_ticks_inside_and_the_observer_restarts) {
  const std::vector<LogRecord> log = log_with_jump(kJumpUs);
  betamu::replay::ReplayOptions opt;
  betamu::replay::ReplayResult res;
  std::string err;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, res, err));
  const std::uint64_t last_a = kT0 + 1992000u;
  const std::uint64_t first_b = kT0 + kJumpUs + 2000u;
  UNSIGNED_LONGS_EQUAL(1, res.gaps.size());
  UNSIGNED_LONGS_EQUAL(last_a, res.gaps[0].last_before_us);
  UNSIGNED_LONGS_EQUAL(first_b, res.gaps[0].first_after_us);
  // 200 ticks on each side, each grid from its segment's first frame, none
  // inside the gap.
  UNSIGNED_LONGS_EQUAL(400, res.ticks.size());
  for (std::size_t k = 0; k < 200; ++k) {
    UNSIGNED_LONGS_EQUAL(kT0 + 2000u + k * 10000u, res.ticks[k].time_us);
    UNSIGNED_LONGS_EQUAL(first_b + k * 10000u, res.ticks[200 + k].time_us);
  }
  // Exactly one BETA_MU, OBSERVER_STATE and FRICTION_DETAIL per tick, stamped
  // with it, and the counters run on across the gap. BETAMU_INFO after them
  // once a second of tick time: ticks 0 and 100 of the first recording, and
  // from the first tick after the gap on a grid of its own (ticks 200, 300).
  constexpr std::size_t kN = betamu::task::kTxFramesPerTick;
  UNSIGNED_LONGS_EQUAL(400 * kN + 4, res.sent.size());
  const auto ticks = by_tick(res.sent);
  UNSIGNED_LONGS_EQUAL(400, ticks.size());
  for (std::size_t k = 0; k < res.ticks.size(); ++k) {
    UNSIGNED_LONGS_EQUAL(res.ticks[k].time_us, ticks[k].front().time_us);
    CHECK_TEXT(tick_frames_are(ticks[k], k % 100 == 0), std::to_string(k).c_str());
  }
  std::vector<betamu::replay::PublishedTick> pub;
  betamu::replay::DecodeStats st;
  betamu::replay::decode_published(res.sent, pub, st);
  UNSIGNED_LONGS_EQUAL(400, pub.size());
  UNSIGNED_LONGS_EQUAL(0, st.bad_crc);
  UNSIGNED_LONGS_EQUAL(0, st.skipped_counters);
  UNSIGNED_LONGS_EQUAL(0, st.repeated_counters);
  // Valid before the gap. After it the inputs of before the gap are days old:
  // BetaValid 0 (steering missing, FaultCode 2) for the five ticks before
  // STEERING's first frame; when it is fresh the observer is re-initialised
  // (the gap is an outage: without it the 50 ms of missing steering would
  // continue with the states of two days ago) and BetaValid is back within
  // the matrix's 200 ms.
  CHECK_TRUE(res.ticks[199].report.beta_mu.beta_valid);
  for (std::size_t k = 200; k < 205; ++k) {
    CHECK_FALSE(res.ticks[k].report.beta_mu.beta_valid);
    UNSIGNED_LONGS_EQUAL(2, res.ticks[k].report.observer_state.fault_code);
  }
  UNSIGNED_LONGS_EQUAL(1, res.stats.estimator_resets);
  std::size_t back = 205;
  while (back < res.ticks.size() && !res.ticks[back].report.beta_mu.beta_valid) ++back;
  CHECK_TEXT(back <= 225, std::to_string(back).c_str());
  // The second recording ends as it does on its own from a fresh task: the
  // restart leaves nothing of the first recording behind.
  betamu::replay::ReplayResult alone;
  CHECK_TRUE(betamu::replay::run_replay(second_recording(kT0 + kJumpUs), opt, alone, err));
  UNSIGNED_LONGS_EQUAL(200, alone.ticks.size());
  DOUBLES_EQUAL(alone.ticks.back().report.outputs.beta_rad, res.ticks.back().report.outputs.beta_rad,
                1e-4);
}

// Two recordings joined in the wrong order: the clock jumps back by a month.
// In file order (no sorting) that is a restart too: the second segment's grid
// starts at its first frame, the task sees its tick time go back (and
// restarts its receive state), and nothing is delivered out of its segment.
TEST(replay_lib, a_jump_back_of_days_is_a_restart_too) {
  std::vector<LogRecord> log = second_recording(kT0 + kJumpUs);
  const std::vector<LogRecord> a = good_log(kT0, 2000);
  log.insert(log.end(), a.begin(), a.end());
  betamu::replay::ReplayOptions opt;
  betamu::replay::ReplayResult res;
  std::string err;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, res, err));
  UNSIGNED_LONGS_EQUAL(1, res.gaps.size());
  UNSIGNED_LONGS_EQUAL(kT0 + kJumpUs + 1992000u, res.gaps[0].last_before_us);
  UNSIGNED_LONGS_EQUAL(kT0 + 2000u, res.gaps[0].first_after_us);
  UNSIGNED_LONGS_EQUAL(0, res.late_frames);
  UNSIGNED_LONGS_EQUAL(400, res.ticks.size());
  for (std::size_t k = 0; k < 200; ++k) {
    UNSIGNED_LONGS_EQUAL(kT0 + kJumpUs + 2000u + k * 10000u, res.ticks[k].time_us);
    UNSIGNED_LONGS_EQUAL(kT0 + 2000u + k * 10000u, res.ticks[200 + k].time_us);
  }
  // BETAMU_INFO at ticks 0 and 100, and again from the jump back on (the task
  // restarts its schedule with its receive state): ticks 200 and 300.
  UNSIGNED_LONGS_EQUAL(400 * betamu::task::kTxFramesPerTick + 4, res.sent.size());
  const auto ticks = by_tick(res.sent);
  UNSIGNED_LONGS_EQUAL(400, ticks.size());
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    CHECK_TEXT(tick_frames_are(ticks[k], k % 100 == 0), std::to_string(k).c_str());
  }
  UNSIGNED_LONGS_EQUAL(1, res.stats.time_jumps_back);
  // Every frame was delivered (none left behind by the jump) and accepted.
  UNSIGNED_LONGS_EQUAL(log.size(), res.delivered);
  CHECK_TRUE(res.ticks[199].report.beta_mu.beta_valid);
  CHECK_TRUE(res.ticks[399].report.beta_mu.beta_valid);
}

TEST(replay_lib, a_gap_of_exactly_60_s_is_ticked_through) {
  // The rule is "more than 60 s": a gap of 60 s is replayed tick by tick (the
  // inputs are missing inside it; the task's own outage rule re-initialises
  // the observer when they return, as the restart does).
  std::vector<LogRecord> log = good_log(kT0, 2000);
  const std::vector<LogRecord> b = good_log(kT0 + 1990000u + 60000000u, 2000);
  log.insert(log.end(), b.begin(), b.end());
  betamu::replay::ReplayOptions opt;
  betamu::replay::ReplayResult res;
  std::string err;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, res, err));
  UNSIGNED_LONGS_EQUAL(0, res.gaps.size());
  // kT0+2 ms .. kT0+1990 ms+60 s+1992 ms in 10 ms steps.
  UNSIGNED_LONGS_EQUAL(6399, res.ticks.size());
  UNSIGNED_LONGS_EQUAL(1, res.stats.estimator_resets);
}

TEST(replay_cli, a_gap_of_days_exits_0_and_names_the_gap_on_stderr) {
  const std::string log = kTmp + "/jump.log";
  write_file(log, log_text(log_with_jump(kJumpUs)));
  const Run r = run_replay_cli(log);
  LONGS_EQUAL(0, r.status);
  UNSIGNED_LONGS_EQUAL(400 * betamu::task::kTxFramesPerTick + 4, count_lines(r.out));  // 400 ticks, 4 BETAMU_INFO
  CHECK_TEXT(r.err.find("gap of 2591998.010000 s between frames at 1700000001.992000 and "
                        "1702592000.002000") != std::string::npos,
             r.err.c_str());
  // One message line; the rest of stderr is the summary (docs/replay-summary.md).
  const std::size_t summary = r.err.find("betamu-replay summary\n");
  CHECK_TEXT(summary != std::string::npos, r.err.c_str());
  UNSIGNED_LONGS_EQUAL(1, count_lines(r.err.substr(0, summary)));
}

TEST_GROUP(replay_spool){};

namespace {

bool same_view(const betamu::canlog::RecordView& a, const betamu::canlog::RecordView& b) {
  const betamu::hal::CanFrame& f = a.frame;
  const betamu::hal::CanFrame& g = b.frame;
  return a.time_us == b.time_us && a.iface == b.iface && a.direction == b.direction &&
         a.error_frame == b.error_frame && f.id == g.id && f.len == g.len && f.extended == g.extended &&
         f.remote == g.remote && f.fd == g.fd && f.flags == g.flags &&
         std::memcmp(f.data, g.data, sizeof f.data) == 0;
}

}  // namespace

// The spool gives back every record as the first pass read it: classic,
// extended, remote, FD (64 bytes) and error frames, directions, and the
// interface whenever it changes (a name of 255 characters too); then the
// second pass reads the file, not the input; a third pass reads it again.
TEST(replay_spool, second_pass_returns_the_first_pass_records_exactly) {
  std::vector<LogRecord> log;
  for (int i = 0; i < 5000; ++i) {
    LogRecord r;
    r.time_us = 1700000000000000ull + static_cast<std::uint64_t>(i) * 997u;
    r.iface = i < 4000 ? "vcan0" : (i < 4500 ? std::string(255, 'x') : "can1");
    r.frame.id = static_cast<std::uint32_t>(i * 7919) & 0x7FFu;
    r.frame.len = static_cast<std::uint8_t>(i % 9);
    for (int b = 0; b < r.frame.len; ++b) r.frame.data[b] = static_cast<std::uint8_t>(i * 31 + b);
    if (i % 11 == 0) {
      r.frame.extended = true;
      r.frame.id = static_cast<std::uint32_t>(i) * 104729u & 0x1FFFFFFFu;
    }
    if (i % 13 == 0) {
      r.frame.remote = true;
      std::memset(r.frame.data, 0, sizeof r.frame.data);
    }
    if (i % 17 == 0) {
      r.frame.fd = true;
      r.frame.remote = false;
      r.frame.flags = static_cast<std::uint8_t>(i & 3);
      r.frame.len = static_cast<std::uint8_t>(i % 65);
      std::memset(r.frame.data, 0, sizeof r.frame.data);  // an FD frame's bytes beyond len are 0
      for (int b = 0; b < r.frame.len; ++b) r.frame.data[b] = static_cast<std::uint8_t>(i + b);
    }
    if (i % 19 == 0) {
      r.error_frame = true;
      r.frame = betamu::hal::CanFrame{};
      r.frame.id = 4;
      r.frame.len = 8;
      r.frame.data[1] = 4;
    }
    r.direction = i % 3 == 0 ? 'R' : (i % 3 == 1 ? 'T' : '\0');
    log.push_back(r);
  }
  betamu::canlog::VectorRecordSource vec(log);
  betamu::replay::SpooledSource spool(vec);
  betamu::canlog::RecordView v;
  std::vector<betamu::canlog::RecordView> views;
  std::vector<std::string> names;
  while (spool.next(v)) {
    views.push_back(v);
    names.emplace_back(v.iface);
  }
  UNSIGNED_LONGS_EQUAL(log.size(), views.size());
  for (int pass = 2; pass <= 3; ++pass) {
    CHECK_TRUE(spool.rewind());
    CHECK_TRUE(spool.replaying());
    std::size_t k = 0;
    while (spool.next(v)) {
      CHECK_TRUE(k < views.size());
      betamu::canlog::RecordView expect = views[k];
      expect.iface = names[k];
      CHECK_TEXT(same_view(v, expect), std::to_string(k).c_str());
      ++k;
    }
    STRCMP_EQUAL("", spool.error().c_str());
    UNSIGNED_LONGS_EQUAL(log.size(), k);
  }
}

// A rewind before the first pass reached the end reads the input again.
TEST(replay_spool, rewind_before_the_end_reads_the_input_again) {
  const std::vector<LogRecord> log = good_log(1700000000000000ull, 200);
  betamu::canlog::VectorRecordSource vec(log);
  betamu::replay::SpooledSource spool(vec);
  betamu::canlog::RecordView v;
  CHECK_TRUE(spool.next(v));
  CHECK_TRUE(spool.rewind());
  CHECK_FALSE(spool.replaying());
  std::size_t n = 0;
  while (spool.next(v)) ++n;
  UNSIGNED_LONGS_EQUAL(log.size(), n);
}

// The replay through the spool is the replay of the records themselves:
// every tick's report and sent frame.
TEST(replay_spool, replay_through_the_spool_equals_the_replay_of_the_records) {
  const std::vector<LogRecord> log = good_log(1700000000000000ull, 3000);
  betamu::replay::ReplayOptions opt;
  betamu::replay::ReplayResult direct;
  std::string err;
  CHECK_TRUE(betamu::replay::run_replay(log, opt, direct, err));

  struct Collect : betamu::replay::TickSink {
    std::vector<std::uint64_t> times;
    std::vector<betamu::hal::CanFrame> sent;
    bool on_tick(const betamu::replay::ReplayTick& t, const betamu::hal::CanFrame* f, std::size_t n) override {
      times.push_back(t.time_us);
      sent.insert(sent.end(), f, f + n);
      return true;
    }
  } sink;
  betamu::canlog::VectorRecordSource vec(log);
  betamu::replay::SpooledSource spool(vec);
  betamu::replay::ReplayResult via;
  CHECK_TRUE(betamu::replay::replay_stream(spool, opt, &sink, via, err));
  CHECK_TRUE(spool.replaying());
  UNSIGNED_LONGS_EQUAL(direct.ticks.size(), sink.times.size());
  UNSIGNED_LONGS_EQUAL(direct.sent.size(), sink.sent.size());
  for (std::size_t k = 0; k < sink.sent.size(); ++k) {
    const betamu::hal::CanFrame& a = direct.sent[k].frame;
    const betamu::hal::CanFrame& b = sink.sent[k];
    CHECK_TEXT(a.id == b.id && a.len == b.len && std::memcmp(a.data, b.data, 8) == 0,
               std::to_string(k).c_str());
  }
  UNSIGNED_LONGS_EQUAL(direct.delivered, via.delivered);
  UNSIGNED_LONGS_EQUAL(direct.records, via.records);
}
