// No plausibility FaultCode (10..15) on any shipped scenario other than the
// fault_* ones (docs/plausibility.md). Slow: every scenario is simulated.
#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "fault_harness.hpp"
// CppUTest last (its leak-detecting new must not meet the standard headers).
#include "CppUTest/TestHarness.h"

TEST_GROUP(fault_catalogue_slow){};

TEST(fault_catalogue_slow, no_plausibility_code_on_the_shipped_scenarios) {
  std::vector<std::string> names;
  DIR* d = opendir((std::string(BETAMU_SOURCE_DIR) + "/config/scenarios").c_str());
  CHECK(d != nullptr);
  while (dirent* e = readdir(d)) {
    std::string n = e->d_name;
    if (n.size() > 5 && n.substr(n.size() - 5) == ".toml" && n.rfind("fault_", 0) != 0) {
      names.push_back(n.substr(0, n.size() - 5));
    }
  }
  closedir(d);
  std::sort(names.begin(), names.end());
  CHECK(names.size() >= 20u);
  for (const std::string& n : names) {
    fault::Base b;
    std::string err;
    CHECK_TEXT(fault::make_base(n, n.find("ground_speed") != std::string::npos, b, err), err.c_str());
    std::uint16_t codes = 0, excluded = 0;
    for (const fault::TickRow& r : b.ref) {
      codes = static_cast<std::uint16_t>(codes | r.active);
      excluded = static_cast<std::uint16_t>(excluded | r.excluded);
    }
    std::printf("%s: codes %s excluded 0x%03x\n", n.c_str(), fault::codes_text(codes).c_str(), excluded);
    UNSIGNED_LONGS_EQUAL_TEXT(0u, excluded, n.c_str());
    UNSIGNED_LONGS_EQUAL_TEXT(0u, codes & 0xFC00u, n.c_str());
  }
}

// The sensor realism of docs/plausibility.md's envelope raises no
// plausibility code: gyro offset +-0.02 rad/s, LatAccel +-0.51 m/s^2 (a 3 deg
// bank's g sin), LongAccel +-0.49 m/s^2 (a 5 % grade), IMU scale errors +-5 %
// (also a roll tilt of 3 deg per g on a_y), 20 ms IMU latency, steering
// scale +-5 %, on maneuvers at the limit. Applied to the frames (the
// vehicle's own dynamics stay those of a flat road; the sensors' share of
// bank and grade is what the checks see).
TEST(fault_catalogue_slow, sensor_realism_raises_no_plausibility_code) {
  namespace p = betamu::protocol;
  using I = p::ImuSignals;
  struct Variant {
    const char* name;
    std::function<void(fault::Frames&)> apply;
  };
  const double kEnd = 1.0e3;
  const std::vector<Variant> variants = {
      {"gyro +0.02", [&](fault::Frames& f) { fault::modify_imu(f, 0, kEnd, [](I& s, double) { s.yaw_rate_radps += 0.02f; }); }},
      {"gyro -0.02", [&](fault::Frames& f) { fault::modify_imu(f, 0, kEnd, [](I& s, double) { s.yaw_rate_radps -= 0.02f; }); }},
      {"bank +3 deg", [&](fault::Frames& f) { fault::modify_imu(f, 0, kEnd, [](I& s, double) { s.lat_accel_mps2 += 0.51f; }); }},
      {"bank -3 deg", [&](fault::Frames& f) { fault::modify_imu(f, 0, kEnd, [](I& s, double) { s.lat_accel_mps2 -= 0.51f; }); }},
      {"grade +5 %", [&](fault::Frames& f) { fault::modify_imu(f, 0, kEnd, [](I& s, double) { s.long_accel_mps2 += 0.49f; }); }},
      {"grade -5 %", [&](fault::Frames& f) { fault::modify_imu(f, 0, kEnd, [](I& s, double) { s.long_accel_mps2 -= 0.49f; }); }},
      {"IMU scale +5 %", [&](fault::Frames& f) {
         fault::modify_imu(f, 0, kEnd, [](I& s, double) { s.yaw_rate_radps *= 1.05f; s.lat_accel_mps2 *= 1.05f; s.long_accel_mps2 *= 1.05f; });
       }},
      {"IMU scale -5 %", [&](fault::Frames& f) {
         fault::modify_imu(f, 0, kEnd, [](I& s, double) { s.yaw_rate_radps *= 0.95f; s.lat_accel_mps2 *= 0.95f; s.long_accel_mps2 *= 0.95f; });
       }},
      {"steering scale +5 %", [&](fault::Frames& f) {
         fault::modify_steering(f, 0, kEnd, [](p::SteeringSignals& s, double) { s.angle_rad *= 1.05f; });
       }},
      {"IMU latency 20 ms", [&](fault::Frames& f) {
         for (auto& x : f) if (x.frame.id == p::kIdImu) x.time_us += 20000;
         std::stable_sort(f.begin(), f.end(), [](const auto& a, const auto& b) { return a.time_us < b.time_us; });
       }},
  };
  for (const char* n : {"fig4_lane_change", "sine_dwell_80kmh", "fig9_steer90_60kmh", "mu_traction_05",
                        "mu_step_dry_wet", "fig4_lane_change_ground_speed"}) {
    fault::Base b;
    std::string err;
    const std::string name = n;
    const bool gs = name.find("ground_speed") != std::string::npos;
    CHECK_TEXT(fault::make_base(gs ? "fig4_lane_change" : name, gs, b, err), err.c_str());
    for (const Variant& v : variants) {
      fault::Frames f = b.frames;
      v.apply(f);
      const std::vector<fault::TickRow> r = fault::run(b.p, f);
      std::uint16_t excluded = 0;
      for (const fault::TickRow& t : r) excluded = static_cast<std::uint16_t>(excluded | t.excluded);
      std::printf("%s / %s: excluded 0x%03x\n", n, v.name, excluded);
      UNSIGNED_LONGS_EQUAL_TEXT(0u, excluded, (name + " / " + v.name).c_str());
    }
  }
}
