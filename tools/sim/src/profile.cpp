// Profiles: sums of steps, ramps, sines, sine with dwell, lane changes and tables.
#include "betamu/sim/profile.hpp"

#include <cmath>

namespace betamu::sim {

namespace {

constexpr double kTwoPi = 6.283185307179586;

double smooth_step01(double x) {  // linear ramp 0..1, clamped
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x;
}

double segment_value(const Segment& s, double t) {
  switch (s.type) {
    case SegmentType::Constant:
      return (t >= s.start_s && t < s.end_s) ? s.value : 0.0;
    case SegmentType::Step: {
      if (t < s.start_s) return 0.0;
      double up = s.ramp_s > 0.0 ? smooth_step01((t - s.start_s) / s.ramp_s) : 1.0;
      if (std::isfinite(s.end_s) && t >= s.end_s) {
        const double down = s.ramp_s > 0.0 ? smooth_step01((t - s.end_s) / s.ramp_s) : 1.0;
        up *= 1.0 - down;
      }
      return s.value * up;
    }
    case SegmentType::Ramp: {
      if (t <= s.start_s) return 0.0;
      if (!(s.end_s > s.start_s) || t >= s.end_s) return s.value;
      return s.value * (t - s.start_s) / (s.end_s - s.start_s);
    }
    case SegmentType::Sine: {
      if (t < s.start_s || s.frequency_hz <= 0.0) return 0.0;
      const double tau = t - s.start_s;
      if (tau > s.cycles / s.frequency_hz) return 0.0;
      return s.value * std::sin(kTwoPi * s.frequency_hz * tau);
    }
    case SegmentType::LaneChange: {
      if (t < s.start_s || s.duration_s <= 0.0) return 0.0;
      const double tau = t - s.start_s;
      if (tau > s.duration_s) return 0.0;
      return s.value * std::sin(kTwoPi * tau / s.duration_s);
    }
    case SegmentType::SineDwell: {
      // NHTSA FMVSS 126: A sin(2 pi f t) up to its second peak (3/4 period),
      // hold -A for the dwell, then the last quarter period back to 0.
      if (t < s.start_s || s.frequency_hz <= 0.0) return 0.0;
      const double tau = t - s.start_s;
      const double t_peak = 0.75 / s.frequency_hz;
      if (tau < t_peak) return s.value * std::sin(kTwoPi * s.frequency_hz * tau);
      if (tau < t_peak + s.dwell_s) return -s.value;
      const double tau2 = tau - s.dwell_s;
      if (tau2 > 1.0 / s.frequency_hz) return 0.0;
      return s.value * std::sin(kTwoPi * s.frequency_hz * tau2);
    }
    case SegmentType::Table: {
      const auto& p = s.points;
      if (p.empty()) return 0.0;
      if (t <= p.front().first) return p.front().second;
      if (t >= p.back().first) return p.back().second;
      for (std::size_t i = 1; i < p.size(); ++i) {
        if (t < p[i].first) {
          const double dt = p[i].first - p[i - 1].first;
          if (dt <= 0.0) return p[i].second;
          const double w = (t - p[i - 1].first) / dt;
          return p[i - 1].second + w * (p[i].second - p[i - 1].second);
        }
      }
      return p.back().second;
    }
  }
  return 0.0;
}

}  // namespace

double Profile::value(double t_s) const {
  double sum = 0.0;
  for (const auto& s : segments) sum += segment_value(s, t_s);
  return sum * scale;
}

double Profile::rate(double t_s) const {
  constexpr double h = 0.0005;
  // Profiles start at t = 0: one-sided there, so that a constant from 0 has rate 0.
  if (t_s < h) return (value(t_s + h) - value(t_s)) / h;
  return (value(t_s + h) - value(t_s - h)) / (2.0 * h);
}

const char* segment_type_name(SegmentType t) {
  switch (t) {
    case SegmentType::Constant: return "constant";
    case SegmentType::Step: return "step";
    case SegmentType::Ramp: return "ramp";
    case SegmentType::Sine: return "sine";
    case SegmentType::SineDwell: return "sine_dwell";
    case SegmentType::LaneChange: return "lane_change";
    case SegmentType::Table: return "table";
  }
  return "?";
}

bool segment_type_from_name(const std::string& name, SegmentType& out) {
  static const SegmentType all[] = {SegmentType::Constant, SegmentType::Step,
                                    SegmentType::Ramp,     SegmentType::Sine,
                                    SegmentType::SineDwell, SegmentType::LaneChange,
                                    SegmentType::Table};
  for (SegmentType t : all) {
    if (name == segment_type_name(t)) {
      out = t;
      return true;
    }
  }
  return false;
}

}  // namespace betamu::sim
