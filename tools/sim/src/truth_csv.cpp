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

const std::vector<Column>& columns() {
  static const std::vector<Column> cols = [] {
    std::vector<Column> c;
    auto s = [&c](const char* n, double TruthRow::*m) { c.push_back({n, m, nullptr, 0}); };
    auto w = [&c](const char* n0, const char* n1, const char* n2, const char* n3,
                  std::array<double, kWheels> TruthRow::*m) {
      c.push_back({n0, nullptr, m, 0});
      c.push_back({n1, nullptr, m, 1});
      c.push_back({n2, nullptr, m, 2});
      c.push_back({n3, nullptr, m, 3});
    };
    c.push_back({"t", nullptr, nullptr, 0});
    s("beta", &TruthRow::beta);
    s("mu", &TruthRow::mu);
    s("vx", &TruthRow::vx);
    s("vy", &TruthRow::vy);
    s("yaw_rate", &TruthRow::yaw_rate);
    s("lat_accel", &TruthRow::lat_accel);
    s("long_accel", &TruthRow::long_accel);
    s("steering_wheel_angle", &TruthRow::steering_wheel_angle);
    s("steering_wheel_rate", &TruthRow::steering_wheel_rate);
    s("road_wheel_angle", &TruthRow::road_wheel_angle);
    s("alpha_f", &TruthRow::alpha_f);
    s("alpha_r", &TruthRow::alpha_r);
    s("fy_f", &TruthRow::fy_f);
    s("fy_r", &TruthRow::fy_r);
    s("fx_f", &TruthRow::fx_f);
    s("fx_r", &TruthRow::fx_r);
    s("N", &TruthRow::n_yaw);
    w("slip_fl", "slip_fr", "slip_rl", "slip_rr", &TruthRow::slip);
    w("fz_fl", "fz_fr", "fz_rl", "fz_rr", &TruthRow::fz);
    w("omega_fl", "omega_fr", "omega_rl", "omega_rr", &TruthRow::omega);
    w("torque_fl", "torque_fr", "torque_rl", "torque_rr", &TruthRow::torque);
    w("fx_fl", "fx_fr", "fx_rl", "fx_rr", &TruthRow::fx);
    w("fy_fl", "fy_fr", "fy_rl", "fy_rr", &TruthRow::fy);
    w("mu_fl", "mu_fr", "mu_rl", "mu_rr", &TruthRow::mu_wheel);
    s("x", &TruthRow::x);
    s("y", &TruthRow::y);
    s("psi", &TruthRow::psi);
    s("distance", &TruthRow::distance);
    return c;
  }();
  return cols;
}

}  // namespace

const std::vector<std::string>& truth_columns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& c : columns()) n.emplace_back(c.name);
    return n;
  }();
  return names;
}

double truth_value(const TruthRow& row, std::size_t index) {
  const Column& c = columns().at(index);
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
  const auto& cols = columns();
  std::string line;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (i) line += ',';
    line += cols[i].name;
  }
  line += '\n';
  os << line;
  std::string buf;
  buf.reserve(1 << 20);
  char num[64];
  for (const TruthRow& r : rows) {
    buf += log_time(r.t_us);
    for (std::size_t i = 1; i < cols.size(); ++i) {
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
