// Sensor messages to CAN frames (shared codec) and to a candump -L log.
#include "betamu/sim/can_output.hpp"

#include <fstream>

#include "betamu/canlog/candump_log.hpp"
#include "betamu/protocol/can_matrix.hpp"

namespace betamu::sim {

namespace p = betamu::protocol;

namespace {

float f(double v) { return static_cast<float>(v); }

}  // namespace

hal::CanFrame to_can_frame(const SensorMessage& m) {
  hal::CanFrame out;
  switch (m.frame) {
    case SensorFrame::Imu: {
      p::ImuSignals s;
      s.yaw_rate_radps = f(m.values[0]);
      s.lat_accel_mps2 = f(m.values[1]);
      s.long_accel_mps2 = f(m.values[2]);
      s.yaw_rate_valid = m.valid[0];
      s.lat_accel_valid = m.valid[1];
      s.long_accel_valid = m.valid[2];
      p::pack_imu(s, m.counter, out);
      break;
    }
    case SensorFrame::Steering: {
      p::SteeringSignals s;
      s.angle_rad = f(m.values[0]);
      s.rate_radps = f(m.values[1]);
      // The matrix has one Valid bit for the frame: cleared when either signal is invalid.
      s.angle_valid = m.valid[0] && m.valid[1];
      p::pack_steering(s, m.counter, out);
      break;
    }
    case SensorFrame::WheelSpeedFront:
    case SensorFrame::WheelSpeedRear: {
      p::WheelSpeedSignals s;
      s.left_radps = f(m.values[0]);
      s.right_radps = f(m.values[1]);
      s.left_valid = m.valid[0];
      s.right_valid = m.valid[1];
      p::pack_wheel_speed(m.frame == SensorFrame::WheelSpeedFront ? p::kIdWheelSpeedFront
                                                                   : p::kIdWheelSpeedRear,
                          s, m.counter, out);
      break;
    }
    case SensorFrame::MotorCurrentFront:
    case SensorFrame::MotorCurrentRear: {
      p::MotorCurrentSignals s;
      s.left_a = f(m.values[0]);
      s.right_a = f(m.values[1]);
      s.left_valid = m.valid[0];
      s.right_valid = m.valid[1];
      p::pack_motor_current(m.frame == SensorFrame::MotorCurrentFront ? p::kIdMotorCurrentFront
                                                                       : p::kIdMotorCurrentRear,
                            s, m.counter, out);
      break;
    }
    case SensorFrame::GroundSpeed:
    case SensorFrame::Count: {
      p::GroundSpeedSignals s;
      s.long_speed_mps = f(m.values[0]);
      s.valid = m.valid[0];
      p::pack_ground_speed(s, m.counter, out);
      break;
    }
  }
  if (m.corruption == Corruption::BadCrc) out.data[7] = static_cast<std::uint8_t>(~out.data[7]);
  if (m.corruption == Corruption::BadDlc) out.len = 7;
  return out;
}

std::vector<hal::TimedCanFrame> to_timed_frames(const std::vector<SensorMessage>& messages) {
  std::vector<hal::TimedCanFrame> out;
  out.reserve(messages.size());
  for (const auto& m : messages) {
    hal::TimedCanFrame t;
    t.time_us = kEpochUs + m.time_us;
    t.frame = to_can_frame(m);
    out.push_back(t);
  }
  return out;
}

void write_candump_log(std::ostream& os, const std::vector<SensorMessage>& messages,
                       const std::string& iface) {
  std::string buf;
  buf.reserve(messages.size() * 48);
  canlog::LogRecord rec;
  rec.iface = iface;
  for (const auto& t : to_timed_frames(messages)) {
    rec.time_us = t.time_us;
    rec.frame = t.frame;
    buf += canlog::format_line(rec);
    buf += '\n';
  }
  os << buf;
}

bool write_candump_log(const std::string& path, const std::vector<SensorMessage>& messages,
                       std::string& error, const std::string& iface) {
  std::ofstream fo(path, std::ios::binary | std::ios::trunc);
  if (!fo) {
    error = path + ": cannot open for writing";
    return false;
  }
  write_candump_log(fo, messages, iface);
  fo.flush();
  if (!fo) {
    error = path + ": write failed";
    return false;
  }
  return true;
}

}  // namespace betamu::sim
