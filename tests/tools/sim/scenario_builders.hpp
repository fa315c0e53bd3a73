// Scenario building blocks shared by the simulator's tests: profile
// segments and a quiet cruise (no sensor noise, speed held by the driver).
// Include after the betamu/sim headers and before CppUTest's.
#pragma once

#include "betamu/sim/scenario.hpp"

namespace betamu::sim::test {

inline Segment constant(double value, double start = 0.0) {
  Segment s;
  s.type = SegmentType::Constant;
  s.value = value;
  s.start_s = start;
  return s;
}

inline Segment step(double value, double start, double ramp) {
  Segment s;
  s.type = SegmentType::Step;
  s.value = value;
  s.start_s = start;
  s.ramp_s = ramp;
  return s;
}

inline Segment ramp(double value, double start, double end) {
  Segment s;
  s.type = SegmentType::Ramp;
  s.value = value;
  s.start_s = start;
  s.end_s = end;
  return s;
}

/// A quiet scenario: no sensor noise, speed held by the driver; the sender
/// jitter as SensorConfig's default unless `jitter_s` is given.
inline Scenario cruise(double speed_mps, double duration_s, double jitter_s = -1.0) {
  Scenario sc;
  sc.name = "test";
  sc.path = "test.toml";
  sc.duration_s = duration_s;
  sc.initial_speed_mps = speed_mps;
  sc.drive.mode = DriveMode::Speed;
  sc.drive.speed_mps.segments.push_back(constant(speed_mps));
  sc.sensors = SensorConfig{};
  if (jitter_s >= 0.0) sc.sensors.jitter_s = jitter_s;
  return sc;
}

}  // namespace betamu::sim::test
