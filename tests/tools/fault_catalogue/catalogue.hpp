// The fault catalogue's entries (docs/plausibility.md, "Fault catalogue").
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "fault_harness.hpp"

namespace fault {

enum class Kind {
  Frame,     ///< a frame-level fault (the receive checks' business)
  Sensor,    ///< a sensor fault: at most 200 ms silent and > 1 deg / 10 % + 0.5 m/s off
  Critical,  ///< a fault of the IMU, the steering or every speed source: also at most
             ///< 200 ms + the detection time valid with beta > 2 deg off
};

struct Entry {
  const char* name;
  bool ground_speed;  ///< base with GROUND_SPEED (fig4_lane_change_ground_speed)
  Kind kind;
  double t0, t1;      ///< the fault's window, s of the frames' clock
  std::function<void(Frames&)> inject;
};

namespace p = betamu::protocol;
inline constexpr double kT0 = 2.5;  ///< faults start in the lane change (2.0 .. 4.5 s)
inline constexpr double kT1 = 4.0;

inline std::vector<Entry> catalogue() {
  using I = p::ImuSignals;
  using S = p::SteeringSignals;
  using W = p::WheelSpeedSignals;
  using G = p::GroundSpeedSignals;
  const double a = kT0, b = kT1;
  std::vector<Entry> e;
  // Frame-level faults.
  e.push_back({"dropout IMU 120 ms", false, Kind::Frame, a, a + 0.12,
               [=](Frames& f) { drop(f, p::kIdImu, a, a + 0.12); }});
  e.push_back({"burst: every input lost 50 ms", false, Kind::Frame, a, a + 0.05, [=](Frames& f) {
                 for (std::uint32_t id : {p::kIdImu, p::kIdSteering, p::kIdWheelSpeedFront,
                                          p::kIdWheelSpeedRear, p::kIdMotorCurrentFront, p::kIdMotorCurrentRear})
                   drop(f, id, a, a + 0.05);
               }});
  e.push_back({"reordering WHEEL_SPEED_FRONT 1.5 s", false, Kind::Frame, a, b,
               [=](Frames& f) { reorder(f, p::kIdWheelSpeedFront, a, b); }});
  e.push_back({"duplicates IMU 1.5 s", false, Kind::Frame, a, b, [=](Frames& f) { duplicate(f, p::kIdImu, a, b); }});
  e.push_back({"stuck counter IMU 1.5 s", false, Kind::Frame, a, b,
               [=](Frames& f) { stuck_counter(f, p::kIdImu, a, b); }});
  e.push_back({"CRC errors STEERING 1.5 s", false, Kind::Frame, a, b,
               [=](Frames& f) { bad_crc(f, p::kIdSteering, a, b); }});
  e.push_back({"DLC errors WHEEL_SPEED_REAR 1.5 s", false, Kind::Frame, a, b,
               [=](Frames& f) { bad_dlc(f, p::kIdWheelSpeedRear, a, b); }});
  e.push_back({"flood of 2000 CRC-correct random frames 1 s", false, Kind::Critical, a, a + 1.0,
               [=](Frames& f) { flood(f, a, a + 1.0, 2000, 7); }});
  // Stuck (value holds, frame alive), frozen (frame repeats, counter included).
  struct Held { float v = 0; bool set = false; };
  auto held = std::make_shared<Held>();
  e.push_back({"yaw rate stuck", false, Kind::Critical, a, b, [=](Frames& f) {
                 auto h = std::make_shared<Held>();
                 modify_imu(f, a, b, [h](I& s, double) { if (!h->set) { h->v = s.yaw_rate_radps; h->set = true; } s.yaw_rate_radps = h->v; });
               }});
  e.push_back({"lat accel stuck", false, Kind::Critical, a, b, [=](Frames& f) {
                 auto h = std::make_shared<Held>();
                 modify_imu(f, a, b, [h](I& s, double) { if (!h->set) { h->v = s.lat_accel_mps2; h->set = true; } s.lat_accel_mps2 = h->v; });
               }});
  e.push_back({"long accel stuck", false, Kind::Sensor, a, b, [=](Frames& f) {
                 auto h = std::make_shared<Held>();
                 modify_imu(f, a, b, [h](I& s, double) { if (!h->set) { h->v = s.long_accel_mps2; h->set = true; } s.long_accel_mps2 = h->v; });
               }});
  e.push_back({"steering stuck", false, Kind::Critical, a, b, [=](Frames& f) {
                 auto h = std::make_shared<Held>();
                 modify_steering(f, a, b, [h](S& s, double) { if (!h->set) { h->v = s.angle_rad; h->set = true; } s.angle_rad = h->v; });
               }});
  e.push_back({"wheel FL stuck", false, Kind::Sensor, a, b, [=](Frames& f) {
                 auto h = std::make_shared<Held>();
                 modify_wheels(f, p::kIdWheelSpeedFront, a, b, [h](W& s, double) { if (!h->set) { h->v = s.left_radps; h->set = true; } s.left_radps = h->v; });
               }});
  e.push_back({"GROUND_SPEED stuck", true, Kind::Sensor, a, b, [=](Frames& f) {
                 auto h = std::make_shared<Held>();
                 modify_ground(f, a, b, [h](G& s, double) { if (!h->set) { h->v = s.long_speed_mps; h->set = true; } s.long_speed_mps = h->v; });
               }});
  e.push_back({"IMU frozen", false, Kind::Critical, a, b, [=](Frames& f) { freeze(f, p::kIdImu, a, b); }});
  e.push_back({"STEERING frozen", false, Kind::Critical, a, b, [=](Frames& f) { freeze(f, p::kIdSteering, a, b); }});
  e.push_back({"WHEEL_SPEED_FRONT frozen", false, Kind::Sensor, a, b,
               [=](Frames& f) { freeze(f, p::kIdWheelSpeedFront, a, b); }});
  e.push_back({"GROUND_SPEED frozen", true, Kind::Sensor, a, b, [=](Frames& f) { freeze(f, p::kIdGroundSpeed, a, b); }});
  // Biased.
  e.push_back({"yaw rate bias +0.05 rad/s", false, Kind::Critical, a, b,
               [=](Frames& f) { modify_imu(f, a, b, [](I& s, double) { s.yaw_rate_radps += 0.05f; }); }});
  e.push_back({"yaw rate bias +0.3 rad/s", false, Kind::Critical, a, b,
               [=](Frames& f) { modify_imu(f, a, b, [](I& s, double) { s.yaw_rate_radps += 0.3f; }); }});
  e.push_back({"lat accel bias +1 m/s^2", false, Kind::Critical, a, b,
               [=](Frames& f) { modify_imu(f, a, b, [](I& s, double) { s.lat_accel_mps2 += 1.0f; }); }});
  e.push_back({"lat accel bias +5 m/s^2", false, Kind::Critical, a, b,
               [=](Frames& f) { modify_imu(f, a, b, [](I& s, double) { s.lat_accel_mps2 += 5.0f; }); }});
  e.push_back({"long accel bias +2 m/s^2", false, Kind::Sensor, a, b,
               [=](Frames& f) { modify_imu(f, a, b, [](I& s, double) { s.long_accel_mps2 += 2.0f; }); }});
  e.push_back({"steering bias +0.5 rad (handwheel)", false, Kind::Critical, a, b,
               [=](Frames& f) { modify_steering(f, a, b, [](S& s, double) { s.angle_rad += 0.5f; }); }});
  e.push_back({"wheel FL bias +10 rad/s", false, Kind::Sensor, a, b,
               [=](Frames& f) { modify_wheels(f, p::kIdWheelSpeedFront, a, b, [](W& s, double) { s.left_radps += 10.0f; }); }});
  e.push_back({"GROUND_SPEED bias +3 m/s", true, Kind::Sensor, a, b,
               [=](Frames& f) { modify_ground(f, a, b, [](G& s, double) { s.long_speed_mps += 3.0f; }); }});
  // Scaled.
  e.push_back({"yaw rate scale x1.2", false, Kind::Critical, a, b,
               [=](Frames& f) { modify_imu(f, a, b, [](I& s, double) { s.yaw_rate_radps *= 1.2f; }); }});
  e.push_back({"lat accel scale x1.2", false, Kind::Critical, a, b,
               [=](Frames& f) { modify_imu(f, a, b, [](I& s, double) { s.lat_accel_mps2 *= 1.2f; }); }});
  e.push_back({"steering scale x1.2", false, Kind::Critical, a, b,
               [=](Frames& f) { modify_steering(f, a, b, [](S& s, double) { s.angle_rad *= 1.2f; }); }});
  e.push_back({"wheel FL scale x1.2", false, Kind::Sensor, a, b,
               [=](Frames& f) { modify_wheels(f, p::kIdWheelSpeedFront, a, b, [](W& s, double) { s.left_radps *= 1.2f; }); }});
  e.push_back({"GROUND_SPEED scale x1.2 (disagrees with the wheels)", true, Kind::Sensor, a, b,
               [=](Frames& f) { modify_ground(f, a, b, [](G& s, double) { s.long_speed_mps *= 1.2f; }); }});
  // Spikes (one frame).
  const double sp = a + 0.3;
  e.push_back({"yaw rate spike +2 rad/s", false, Kind::Critical, sp, sp + 0.01,
               [=](Frames& f) { modify_imu(f, sp, sp + 0.01, [](I& s, double) { s.yaw_rate_radps += 2.0f; }); }});
  e.push_back({"lat accel spike +20 m/s^2", false, Kind::Critical, sp, sp + 0.01,
               [=](Frames& f) { modify_imu(f, sp, sp + 0.01, [](I& s, double) { s.lat_accel_mps2 += 20.0f; }); }});
  e.push_back({"long accel 32.767 m/s^2 for 0.3 s", false, Kind::Sensor, sp, sp + 0.3,
               [=](Frames& f) { modify_imu(f, sp, sp + 0.3, [](I& s, double) { s.long_accel_mps2 = 32.767f; }); }});
  e.push_back({"steering spike +3 rad", false, Kind::Critical, sp, sp + 0.01,
               [=](Frames& f) { modify_steering(f, sp, sp + 0.01, [](S& s, double) { s.angle_rad += 3.0f; }); }});
  e.push_back({"wheel FL spike to 0", false, Kind::Sensor, sp, sp + 0.01,
               [=](Frames& f) { modify_wheels(f, p::kIdWheelSpeedFront, sp, sp + 0.01, [](W& s, double) { s.left_radps = 0.0f; }); }});
  e.push_back({"GROUND_SPEED spike +10 m/s", true, Kind::Sensor, sp, sp + 0.01,
               [=](Frames& f) { modify_ground(f, sp, sp + 0.01, [](G& s, double) { s.long_speed_mps += 10.0f; }); }});
  // Zero at power-up (the first 50 ms) and after a sender reboot (50 ms of 0).
  e.push_back({"IMU zero at power-up", false, Kind::Critical, 0.0, 0.05,
               [=](Frames& f) { modify_imu(f, 0.0, 0.05, [](I& s, double) { s.yaw_rate_radps = s.lat_accel_mps2 = s.long_accel_mps2 = 0.0f; }); }});
  e.push_back({"steering zero at power-up", false, Kind::Critical, 0.0, 0.05,
               [=](Frames& f) { modify_steering(f, 0.0, 0.05, [](S& s, double) { s.angle_rad = 0.0f; }); }});
  e.push_back({"wheel speeds zero at power-up", false, Kind::Critical, 0.0, 0.05, [=](Frames& f) {
                 modify_wheels(f, p::kIdWheelSpeedFront, 0.0, 0.05, [](W& s, double) { s.left_radps = s.right_radps = 0.0f; });
                 modify_wheels(f, p::kIdWheelSpeedRear, 0.0, 0.05, [](W& s, double) { s.left_radps = s.right_radps = 0.0f; });
               }});
  e.push_back({"GROUND_SPEED zero at power-up", true, Kind::Sensor, 0.0, 0.05,
               [=](Frames& f) { modify_ground(f, 0.0, 0.05, [](G& s, double) { s.long_speed_mps = 0.0f; }); }});
  e.push_back({"IMU sender reboot", false, Kind::Critical, a, a + 0.05, [=](Frames& f) { reboot(f, p::kIdImu, a, 0.05); }});
  e.push_back({"STEERING sender reboot", false, Kind::Critical, a, a + 0.05,
               [=](Frames& f) { reboot(f, p::kIdSteering, a, 0.05); }});
  e.push_back({"WHEEL_SPEED_FRONT sender reboot", false, Kind::Sensor, a, a + 0.05,
               [=](Frames& f) { reboot(f, p::kIdWheelSpeedFront, a, 0.05); }});
  e.push_back({"WHEEL_SPEED_REAR sender reboot", false, Kind::Sensor, a, a + 0.05,
               [=](Frames& f) { reboot(f, p::kIdWheelSpeedRear, a, 0.05); }});
  e.push_back({"GROUND_SPEED sender reboot", true, Kind::Sensor, a, a + 0.05,
               [=](Frames& f) { reboot(f, p::kIdGroundSpeed, a, 0.05); }});
  // One wheel sensor failing (reads 0 from then on, frame alive).
  e.push_back({"wheel FL sensor fails to 0", false, Kind::Sensor, a, 10.0,
               [=](Frames& f) { modify_wheels(f, p::kIdWheelSpeedFront, a, 100.0, [](W& s, double) { s.left_radps = 0.0f; }); }});
  (void)held;
  return e;
}

}  // namespace fault
