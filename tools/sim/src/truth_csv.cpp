// Truth CSV writer.
#include "betamu/sim/truth_csv.hpp"

#include <charconv>
#include <cinttypes>
#include <cstdio>
#include <fstream>

namespace betamu::sim {

namespace {

struct Column {
  const char* name;
  double TruthRow::*scalar;
  std::array<double, kWheels> TruthRow::*wheels;
  std::size_t wheel;
};

#define BETAMU_S(n, m) {n, &TruthRow::m, nullptr, 0}
#define BETAMU_W(n0, n1, n2, n3, m) \
  {n0, nullptr, &TruthRow::m, 0}, {n1, nullptr, &TruthRow::m, 1}, {n2, nullptr, &TruthRow::m, 2}, \
      {n3, nullptr, &TruthRow::m, 3}

// A constant table (no allocation): the CSV's columns in order.
const Column kColumns[] = {
    {"t", nullptr, nullptr, 0},
    BETAMU_S("beta", beta),
    BETAMU_S("mu", mu),
    BETAMU_S("vx", vx),
    BETAMU_S("vy", vy),
    BETAMU_S("yaw_rate", yaw_rate),
    BETAMU_S("lat_accel", lat_accel),
    BETAMU_S("long_accel", long_accel),
    BETAMU_S("steering_wheel_angle", steering_wheel_angle),
    BETAMU_S("steering_wheel_rate", steering_wheel_rate),
    BETAMU_S("road_wheel_angle", road_wheel_angle),
    BETAMU_S("alpha_f", alpha_f),
    BETAMU_S("alpha_r", alpha_r),
    BETAMU_S("fy_f", fy_f),
    BETAMU_S("fy_r", fy_r),
    BETAMU_S("fx_f", fx_f),
    BETAMU_S("fx_r", fx_r),
    BETAMU_S("N", n_yaw),
    BETAMU_W("slip_fl", "slip_fr", "slip_rl", "slip_rr", slip),
    BETAMU_W("fz_fl", "fz_fr", "fz_rl", "fz_rr", fz),
    BETAMU_W("omega_fl", "omega_fr", "omega_rl", "omega_rr", omega),
    BETAMU_W("torque_fl", "torque_fr", "torque_rl", "torque_rr", torque),
    BETAMU_W("fx_fl", "fx_fr", "fx_rl", "fx_rr", fx),
    BETAMU_W("fy_fl", "fy_fr", "fy_rl", "fy_rr", fy),
    BETAMU_W("mu_fl", "mu_fr", "mu_rl", "mu_rr", mu_wheel),
    BETAMU_S("x", x),
    BETAMU_S("y", y),
    BETAMU_S("psi", psi),
    BETAMU_S("distance", distance),
    // Appended (readers find columns by name; the interface's come first).
    BETAMU_S("u", u),
    BETAMU_S("u_f", u_f),
    BETAMU_S("u_r", u_r),
    BETAMU_W("peak_ratio_fl", "peak_ratio_fr", "peak_ratio_rl", "peak_ratio_rr", peak_ratio),
    BETAMU_S("roll", roll),
    BETAMU_S("imu_lat_accel", imu_lat_accel),
    BETAMU_S("imu_long_accel", imu_long_accel),
};
#undef BETAMU_S
#undef BETAMU_W
constexpr std::size_t kColumnCount = sizeof(kColumns) / sizeof(kColumns[0]);

}  // namespace

std::vector<std::string> truth_columns() {
  std::vector<std::string> n;
  for (const auto& c : kColumns) n.emplace_back(c.name);
  return n;
}

double truth_value(const TruthRow& row, std::size_t index) {
  const Column& c = kColumns[index < kColumnCount ? index : 0];
  if (c.scalar != nullptr) return row.*(c.scalar);
  if (c.wheels != nullptr) return (row.*(c.wheels))[c.wheel];
  return static_cast<double>(row.t_us) * 1e-6;
}

std::string log_time(std::uint64_t t_us) {
  const std::uint64_t abs_us = kEpochUs + t_us;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%" PRIu64 ".%06" PRIu64, abs_us / 1000000u, abs_us % 1000000u);
  return buf;
}

void write_truth_csv(std::ostream& os, const std::vector<TruthRow>& rows) {
  std::string line;
  for (std::size_t i = 0; i < kColumnCount; ++i) {
    if (i) line += ',';
    line += kColumns[i].name;
  }
  line += '\n';
  os << line;
  std::string buf;
  buf.reserve(1 << 20);
  char num[64];
  for (const TruthRow& r : rows) {
    buf += log_time(r.t_us);
    for (std::size_t i = 1; i < kColumnCount; ++i) {
      buf += ',';
      double v = truth_value(r, i);
      if (v == 0.0) v = 0.0;  // no "-0"
      const auto res = std::to_chars(num, num + sizeof num, v, std::chars_format::general, 9);
      buf.append(num, res.ptr);
    }
    buf += '\n';
    if (buf.size() > (1u << 20) - 4096) {
      os << buf;
      buf.clear();
    }
  }
  os << buf;
}

bool write_truth_csv(const std::string& path, const std::vector<TruthRow>& rows,
                     std::string& error) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) {
    error = path + ": cannot open for writing";
    return false;
  }
  write_truth_csv(f, rows);
  f.flush();
  if (!f) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace betamu::sim
