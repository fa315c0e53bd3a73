// betamu-bench: the kernels of docs/performance.md, each as a Google Benchmark
// (wall time, ns) and as a plain loop for callgrind instruction counts:
//
//   betamu-bench [google benchmark options]      ns per operation
//   betamu-bench --count KERNEL N                 N operations of KERNEL, no
//                                                  timing (tools/bench runs it
//                                                  under callgrind at 2N and N)
//
// Kernels: step_default, step_paper, step_linear, step_traction, step_hostile
// (one Estimator::step), tick (one ControlTask::tick with the six input frames
// of a 10 ms period), decode (unpack of one IMU frame plus its receive check),
// encode (pack_beta_mu), logline (canlog::parse_line of one candump -L line),
// their hand-written minimal references ref_decode, ref_encode, ref_logline,
// and the libm calls the minimum table counts (atanf, sinf, cosf, tanf,
// sqrtf, expf; atan_approx: the tire laws' own atan, tire.hpp, counted as
// one of them). Inputs are deterministic (a fixed linear congruential
// sequence); every result feeds a sink so that nothing is optimised away.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include <CLI/CLI.hpp>

#include "betamu/canlog/candump_log.hpp"
#include "betamu/core/estimator.hpp"
#include "betamu/core/tire.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/version/version.hpp"
#include "betamu/protocol/rx_check.hpp"
#include "betamu/task/control_task.hpp"

namespace {

namespace protocol = betamu::protocol;
using betamu::hal::CanFrame;
using betamu::hal::TimedCanFrame;

volatile float g_sink_f = 0.0f;
volatile std::uint32_t g_sink_u = 0;

std::uint32_t lcg(std::uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return s;
}
float unit(std::uint32_t& s) { return static_cast<float>(lcg(s) >> 8) / 16777216.0f; }  // [0, 1)

// ---- estimation step ------------------------------------------------------

enum class StepKind { Default, Paper, Linear, Traction, Hostile };

struct StepKernel {
  betamu::Params p = betamu::default_params();
  betamu::core::Estimator est;
  betamu::core::EstimatorOutputs out;
  StepKind kind;
  std::uint64_t k = 0;
  std::uint32_t seed = 12345u;
  float i_traction_a = 0.0f;

  explicit StepKernel(StepKind kd) : kind(kd) {
    if (kd == StepKind::Paper) p.observer.gain = betamu::GainStructure::Paper;
    if (kd == StepKind::Linear) p.observer.model = betamu::ObserverModel::Linear;
    const float fz_n = p.vehicle.mass_kg * 9.81f / 4.0f;
    i_traction_a = 0.3f * fz_n * p.wheel.radius_m / p.wheel.motor_torque_constant_nm_per_a;
    est.init(p);
    for (int i = 0; i < 200; ++i) run();  // past the start-up transients
  }

  // As tests/firmware/core/step_bench.cpp: a steady 4 m/s^2 corner with
  // traction; "traction": straight traction at 2.8 m/s^2 with 2 % slip
  // (longitudinal mu identification on every wheel, speed wrapped every
  // 20 s); "hostile": every input drawn at random over its CAN range, the
  // validity flags flipping, so that the plausibility checks, the guards and
  // the re-initialisations run.
  void run() {
    betamu::core::EstimatorInputs in;
    ++k;
    in.time_us = 10000ull * k;
    const float kf = static_cast<float>(k % 100000u);
    in.road_wheel_angle_rad = 0.03f + 0.001f * std::sin(0.01f * kf);
    in.yaw_rate_radps = 0.2f;
    in.lat_accel_mps2 = 4.0f;
    in.long_accel_mps2 = 1.0f;
    for (int i = 0; i < 4; ++i) {
      in.wheel_speed_radps[i] = 20.0f / 0.28f * (1.0f + 0.002f * static_cast<float>(i));
      in.motor_current_a[i] = 60.0f;
      in.wheel_speed_valid[i] = in.motor_current_valid[i] = true;
    }
    in.yaw_rate_valid = in.lat_accel_valid = in.long_accel_valid = in.steering_valid = true;
    if (kind == StepKind::Traction) {
      const float v_mps = 10.0f + 2.8f * 0.01f * static_cast<float>(k % 2000u);
      in.road_wheel_angle_rad = 0.0f;
      in.yaw_rate_radps = 0.0f;
      in.lat_accel_mps2 = 0.0f;
      in.long_accel_mps2 = 2.8f;
      for (int i = 0; i < 4; ++i) {
        in.wheel_speed_radps[i] = v_mps * 1.02f / p.wheel.radius_m;
        in.motor_current_a[i] = i_traction_a;
      }
    } else if (kind == StepKind::Hostile) {
      in.road_wheel_angle_rad = (unit(seed) - 0.5f) * 1.2f;
      in.yaw_rate_radps = (unit(seed) - 0.5f) * 6.0f;
      in.lat_accel_mps2 = (unit(seed) - 0.5f) * 60.0f;
      in.long_accel_mps2 = (unit(seed) - 0.5f) * 60.0f;
      for (int i = 0; i < 4; ++i) {
        in.wheel_speed_radps[i] = (unit(seed) - 0.1f) * 300.0f;
        in.motor_current_a[i] = (unit(seed) - 0.5f) * 1200.0f;
        in.wheel_speed_valid[i] = (lcg(seed) & 7u) != 0u;
        in.motor_current_valid[i] = (lcg(seed) & 7u) != 0u;
      }
      in.yaw_rate_valid = (lcg(seed) & 15u) != 0u;
      in.steering_valid = (lcg(seed) & 15u) != 0u;
    }
    est.step(in, out);
    g_sink_f = out.beta_rad;
  }
};

// ---- control task tick ----------------------------------------------------

class ArraySource final : public betamu::task::FrameSource {
 public:
  TimedCanFrame frames[8];
  int n = 0, i = 0;
  bool next(TimedCanFrame& out) override {
    if (i >= n) return false;
    out = frames[i++];
    return true;
  }
};

class NullSink final : public betamu::task::FrameSink {
 public:
  bool send(const CanFrame& f) override {
    g_sink_u = f.data[0];
    return true;
  }
};

struct TickKernel {
  betamu::task::ControlTask task;
  ArraySource src;
  NullSink sink;
  CanFrame pre[16][6];  // the six input frames of each counter value
  std::uint64_t n = 0;

  TickKernel() {
    task.init(betamu::default_params());
    const float w = 20.0f / 0.28f;
    for (std::uint8_t c = 0; c < 16; ++c) {
      protocol::ImuSignals imu;
      imu.yaw_rate_radps = 0.2f;
      imu.lat_accel_mps2 = 4.0f;
      imu.long_accel_mps2 = 1.0f;
      imu.yaw_rate_valid = imu.lat_accel_valid = imu.long_accel_valid = true;
      protocol::pack_imu(imu, c, pre[c][0]);
      protocol::SteeringSignals st;
      st.angle_rad = 0.45f;
      st.angle_valid = true;
      protocol::pack_steering(st, c, pre[c][1]);
      protocol::WheelSpeedSignals ws{w, w * 1.002f, true, true};
      protocol::pack_wheel_speed(protocol::kIdWheelSpeedFront, ws, c, pre[c][2]);
      protocol::pack_wheel_speed(protocol::kIdWheelSpeedRear, ws, c, pre[c][3]);
      protocol::MotorCurrentSignals mc{60.0f, 60.0f, true, true};
      protocol::pack_motor_current(protocol::kIdMotorCurrentFront, mc, c, pre[c][4]);
      protocol::pack_motor_current(protocol::kIdMotorCurrentRear, mc, c, pre[c][5]);
    }
    for (int i = 0; i < 200; ++i) run();
  }
  void run() {
    // frames of slot n-1 arrive 2 ms after its boundary; the tick at n * 10 ms
    src.n = 0;
    src.i = 0;
    if (n > 0) {
      const std::uint8_t c = static_cast<std::uint8_t>(n & 15u);
      for (int j = 0; j < 6; ++j) {
        src.frames[j].frame = pre[c][j];
        src.frames[j].time_us = (n - 1) * 10000ull + 2000ull + static_cast<std::uint64_t>(j);
      }
      src.n = 6;
    }
    task.tick(n * 10000ull, src, sink, nullptr);
    ++n;
  }
};

// ---- frame decode / encode -----------------------------------------------

struct DecodeKernel {
  CanFrame pre[16];
  protocol::RxCheckTable rx;
  std::uint64_t n = 0;
  DecodeKernel() {
    protocol::ImuSignals s;
    s.yaw_rate_radps = 0.2f;
    s.lat_accel_mps2 = 4.0f;
    s.long_accel_mps2 = 1.0f;
    s.yaw_rate_valid = s.lat_accel_valid = s.long_accel_valid = true;
    for (std::uint8_t c = 0; c < 16; ++c) protocol::pack_imu(s, c, pre[c]);
  }
  void run() {
    const CanFrame& f = pre[n & 15u];
    const protocol::RxVerdict v = rx.check(f, 10000ull * (n + 1));
    protocol::ImuSignals s;
    if (v == protocol::RxVerdict::Accepted && protocol::unpack_imu(f, s)) g_sink_f = s.yaw_rate_radps;
    ++n;
  }
};

struct EncodeKernel {
  protocol::BetaMuSignals s;
  std::uint8_t c = 0;
  CanFrame out;
  std::uint32_t seed = 7u;
  void run() {
    s.body_slip_angle_rad = (unit(seed) - 0.5f) * 0.2f;
    s.road_friction = unit(seed);
    s.vehicle_speed_mps = 20.0f;
    s.status.flags.beta_valid = s.status.flags.mu_identified = true;
    protocol::pack_beta_mu(s, c, out);
    c = protocol::next_counter(c);
    g_sink_u = out.data[7];
  }
};

// Minimal references: what the same job needs written by hand for this one
// frame layout (the CAN matrix's IMU frame: three int16 little-endian
// signals, validity bits in byte 6's high nibble, counter in its low nibble,
// CRC-8/SAE-J1850 in byte 7; docs/can-protocol.md), a table CRC, no generality.
std::uint8_t g_crc_table[256];
void init_crc_table() {
  for (unsigned b = 0; b < 256; ++b) {
    std::uint8_t crc = static_cast<std::uint8_t>(b);
    for (int k = 0; k < 8; ++k) crc = static_cast<std::uint8_t>((crc & 0x80u) ? ((crc << 1) ^ 0x1Du) : (crc << 1));
    g_crc_table[b] = crc;
  }
}
inline std::uint8_t ref_crc(std::uint32_t id, const std::uint8_t* d) {
  std::uint8_t c = 0xFF;
  c = g_crc_table[c ^ static_cast<std::uint8_t>(id)];
  c = g_crc_table[c ^ static_cast<std::uint8_t>(id >> 8)];
  for (int i = 0; i < 7; ++i) c = g_crc_table[c ^ d[i]];
  return static_cast<std::uint8_t>(c ^ 0xFFu);
}

struct RefDecodeKernel {
  CanFrame pre[16];
  std::uint8_t last_counter = 0xFF;
  std::uint64_t last_us = 0, n = 0;
  RefDecodeKernel() {
    DecodeKernel d;
    for (int i = 0; i < 16; ++i) pre[i] = d.pre[i];
  }
  void run() {
    const CanFrame& f = pre[n & 15u];
    const std::uint64_t t = 10000ull * (n + 1);
    ++n;
    if (f.id != protocol::kIdImu || f.len != 8 || ref_crc(f.id, f.data) != f.data[7]) return;
    const std::uint8_t c = f.data[6] & 0x0Fu;
    if (c == last_counter) return;
    last_counter = c;
    last_us = t;
    const std::int16_t yaw = static_cast<std::int16_t>(f.data[0] | (f.data[1] << 8));
    g_sink_f = static_cast<float>(yaw) * protocol::kScaleYawRate;
  }
};

struct RefEncodeKernel {
  std::uint8_t c = 0;
  CanFrame out;
  std::uint32_t seed = 7u;
  void run() {
    const float beta = (unit(seed) - 0.5f) * 0.2f, mu = unit(seed);
    const std::int16_t b = static_cast<std::int16_t>(std::lrintf(beta / protocol::kScaleSlipAngle));
    const std::uint16_t m = static_cast<std::uint16_t>(std::lrintf(mu / protocol::kScaleFriction));
    out.id = protocol::kIdBetaMu;
    out.len = 8;
    out.data[0] = static_cast<std::uint8_t>(b);
    out.data[1] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(b) >> 8);
    out.data[2] = static_cast<std::uint8_t>(m);
    out.data[3] = static_cast<std::uint8_t>(m >> 8);
    const std::int16_t v = static_cast<std::int16_t>(std::lrintf(20.0f / protocol::kScaleVehicleSpeed));
    out.data[4] = static_cast<std::uint8_t>(v);
    out.data[5] = static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) >> 8);
    out.data[6] = static_cast<std::uint8_t>(c | 0x30u);  // counter, BetaValid, MuIdentified
    out.data[7] = ref_crc(out.id, out.data);
    c = static_cast<std::uint8_t>((c + 1u) & 15u);
    g_sink_u = out.data[7];
  }
};

// ---- log line ---------------------------------------------------------------

const char* const kLines[4] = {
    "(1700000000.123456) vcan0 100#D007A00FE803F00A",
    "(1700000000.124456) vcan0 110#401F401F00003C5A",
    "(1700000000.125456) vcan0 121#B80BB80B0000300E",
    "(1700000000.126456) vcan0 201#0100020003000400",
};

struct LogLineKernel {
  betamu::canlog::LogRecord r;
  std::string reason;
  unsigned n = 0;
  void run() {
    bool is_record = false;
    betamu::canlog::parse_line(kLines[n++ & 3u], r, is_record, reason);
    g_sink_u = r.frame.data[0];
  }
};

inline int hexval(char ch) {
  if (ch >= '0' && ch <= '9') return ch - '0';
  if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
  if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
  return -1;
}

// The reference parser: "(SECONDS.MICROS) IFACE ID#DATA", standard 11-bit
// data frames only, integer timestamp, interface kept as a view.
struct RefLogLineKernel {
  std::uint64_t t_us = 0;
  std::string_view iface;
  CanFrame f;
  unsigned n = 0;
  bool parse(const char* s) {
    if (*s++ != '(') return false;
    std::uint64_t sec = 0, us = 0;
    while (*s >= '0' && *s <= '9') sec = sec * 10u + static_cast<unsigned>(*s++ - '0');
    if (*s++ != '.') return false;
    for (int i = 0; i < 6; ++i) {
      if (*s < '0' || *s > '9') return false;
      us = us * 10u + static_cast<unsigned>(*s++ - '0');
    }
    if (*s++ != ')' || *s++ != ' ') return false;
    const char* b = s;
    while (*s != ' ' && *s != 0) ++s;
    iface = std::string_view(b, static_cast<std::size_t>(s - b));
    if (*s++ != ' ') return false;
    std::uint32_t id = 0;
    for (int i = 0; i < 3; ++i) {
      const int h = hexval(*s++);
      if (h < 0) return false;
      id = (id << 4) | static_cast<unsigned>(h);
    }
    if (*s++ != '#') return false;
    std::uint8_t len = 0;
    while (len < 8) {
      const int h = hexval(s[0]);
      if (h < 0) break;
      const int l = hexval(s[1]);
      if (l < 0) return false;
      f.data[len++] = static_cast<std::uint8_t>((h << 4) | l);
      s += 2;
    }
    f.id = id;
    f.len = len;
    t_us = sec * 1000000u + us;
    return *s == 0;
  }
  void run() {
    if (parse(kLines[n++ & 3u])) g_sink_u = f.data[0] + static_cast<std::uint32_t>(t_us);
  }
};

// ---- libm -------------------------------------------------------------------

template <float (*F)(float), int kLo, int kHi>
struct LibmKernel {
  std::uint32_t seed = 99u;
  void run() {
    // argument uniform in [kLo/10, kHi/10): the ranges the estimator uses
    const float x = static_cast<float>(kLo) * 0.1f + unit(seed) * static_cast<float>(kHi - kLo) * 0.1f;
    g_sink_f = F(x);
  }
};
float f_atan(float x) { return atanf(x); }
// The estimator's own atan (tire.hpp): what its tire laws call instead of atanf.
float f_atan_approx(float x) { return betamu::core::atan_approx(x); }
float f_sin(float x) { return sinf(x); }
float f_cos(float x) { return cosf(x); }
float f_tan(float x) { return tanf(x); }
float f_sqrt(float x) { return sqrtf(x); }
float f_exp(float x) { return expf(x); }
// The LCG and the scaling alone, subtracted from the libm rows.
float f_none(float x) { return x; }

using LibmNone = LibmKernel<f_none, -20, 20>;
using LibmAtan = LibmKernel<f_atan, -20, 20>;
using LibmAtanApprox = LibmKernel<f_atan_approx, -20, 20>;
using LibmSin = LibmKernel<f_sin, -10, 10>;
using LibmCos = LibmKernel<f_cos, -10, 10>;
using LibmTan = LibmKernel<f_tan, -10, 10>;
using LibmSqrt = LibmKernel<f_sqrt, 0, 1000>;
using LibmExp = LibmKernel<f_exp, -50, 10>;

// ---- registry ---------------------------------------------------------------

template <class K>
void run_n(long n) {
  static K k;  // static: Estimator and ControlTask are large
  for (long i = 0; i < n; ++i) k.run();
}
template <class K>
void bm(benchmark::State& st) {
  static K k;
  for (auto _ : st) k.run();
}

template <StepKind kK>
struct StepOf : StepKernel {
  StepOf() : StepKernel(kK) {}
};

struct Entry {
  const char* name;
  void (*count)(long);
  void (*bench)(benchmark::State&);
};

#define ENTRY(name, K) {name, &run_n<K>, &bm<K>}
const Entry kEntries[] = {
    ENTRY("step_default", StepOf<StepKind::Default>),
    ENTRY("step_paper", StepOf<StepKind::Paper>),
    ENTRY("step_linear", StepOf<StepKind::Linear>),
    ENTRY("step_traction", StepOf<StepKind::Traction>),
    ENTRY("step_hostile", StepOf<StepKind::Hostile>),
    ENTRY("tick", TickKernel),
    ENTRY("decode", DecodeKernel),
    ENTRY("ref_decode", RefDecodeKernel),
    ENTRY("encode", EncodeKernel),
    ENTRY("ref_encode", RefEncodeKernel),
    ENTRY("logline", LogLineKernel),
    ENTRY("ref_logline", RefLogLineKernel),
    ENTRY("libm_none", LibmNone),
    ENTRY("atanf", LibmAtan),
    ENTRY("atan_approx", LibmAtanApprox),
    ENTRY("sinf", LibmSin),
    ENTRY("cosf", LibmCos),
    ENTRY("tanf", LibmTan),
    ENTRY("sqrtf", LibmSqrt),
    ENTRY("expf", LibmExp),
};
#undef ENTRY

}  // namespace

int main(int argc, char** argv) {
  init_crc_table();
  std::vector<std::string> count;  // KERNEL N
  bool list = false;
  CLI::App app{"betamu-bench: the kernels of docs/performance.md as Google Benchmarks (ns per\n"
               "operation) and, with --count, as plain loops for callgrind instruction counts."};
  app.add_option("--count", count, "KERNEL N: N operations of KERNEL, no timing (tools/bench)")
      ->expected(2);
  app.add_flag("--list", list, "print the kernels' names and exit");
  app.allow_extras();  // Google Benchmark's own options
  app.footer("Other options are Google Benchmark's (--benchmark_filter=REGEX, --benchmark_format=json,\n"
             "--benchmark_min_time=S, ...); an option neither knows exits 2.");
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "betamu-bench")) return *rc;
  if (!count.empty()) {
    char* end = nullptr;
    const long n = std::strtol(count[1].c_str(), &end, 10);
    if (end == count[1].c_str() || *end != '\0' || n < 1) {
      std::fprintf(stderr, "betamu-bench: --count: N must be a positive integer, not %s\n", count[1].c_str());
      return betamu::version::kExitBadArguments;
    }
    for (const Entry& e : kEntries) {
      if (count[0] == e.name) {
        e.count(n);
        return 0;
      }
    }
    std::fprintf(stderr, "betamu-bench: unknown kernel %s (see --list)\n", count[0].c_str());
    return betamu::version::kExitBadArguments;
  }
  if (list) {
    for (const Entry& e : kEntries) std::printf("%s\n", e.name);
    return 0;
  }
  // Google Benchmark parses what CLI11 left.
  std::vector<std::string> rest = app.remaining();
  std::vector<char*> bargv{argv[0]};
  for (std::string& r : rest) bargv.push_back(r.data());
  int bargc = static_cast<int>(bargv.size());
  bargv.push_back(nullptr);
  for (const Entry& e : kEntries) benchmark::RegisterBenchmark(e.name, e.bench);
  benchmark::Initialize(&bargc, bargv.data());
  if (benchmark::ReportUnrecognizedArguments(bargc, bargv.data())) return betamu::version::kExitBadArguments;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
