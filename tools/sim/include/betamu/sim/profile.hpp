// Time profiles of the driver and the road: a sum of segments (docs/simulator.md,
// "Scenario format").
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace betamu::sim {

enum class SegmentType { Constant, Step, Ramp, Sine, SineDwell, LaneChange, Table };

/// One segment of a profile. Times in s; values in the profile's unit.
struct Segment {
  SegmentType type = SegmentType::Constant;
  double start_s = 0.0;
  double end_s = std::numeric_limits<double>::infinity();
  double value = 0.0;         ///< constant, step, ramp: final value; sines: amplitude
  double ramp_s = 0.0;        ///< step: rise (and fall) time, s
  double frequency_hz = 0.0;  ///< sine, sine_dwell
  double cycles = 1.0;        ///< sine: number of periods
  double dwell_s = 0.5;       ///< sine_dwell: hold at the second peak, s
  double duration_s = 0.0;    ///< lane_change: duration of the one sine period, s
  std::vector<std::pair<double, double>> points;  ///< table: (t, value), t increasing
};

/// Sum of segments; value and time derivative at time t (s).
class Profile {
 public:
  std::vector<Segment> segments;
  double scale = 1.0;  ///< applied to every value (unit conversion)

  bool empty() const { return segments.empty(); }
  double value(double t_s) const;
  /// Time derivative (central difference over 1 ms, one-sided at t < 0.5 ms).
  double rate(double t_s) const;
};

const char* segment_type_name(SegmentType t);
bool segment_type_from_name(const std::string& name, SegmentType& out);

}  // namespace betamu::sim
