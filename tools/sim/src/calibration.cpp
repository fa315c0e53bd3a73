// Steady-state axle characteristic and its half-peak shape figure.
#include "betamu/sim/calibration.hpp"

#include <cmath>

namespace betamu::sim {

double axle_steady_force(const TruthVehicle& v, bool front, double alpha_rad, double mu) {
  const double fz0 = v.static_load_n(front);
  const double l = v.wheelbase_m();
  // Steady cornering: F_yf = m a_y l_r / L, F_yr = m a_y l_f / L.
  const double arm = front ? v.lr_m : v.lf_m;
  const double share = front ? v.chassis.roll_stiffness_front_share
                             : 1.0 - v.chassis.roll_stiffness_front_share;
  const double track = front ? v.track_front_m : v.track_rear_m;
  TireCorner corner;
  corner.cornering_stiffness_n_per_rad =
      front ? v.cornering_stiffness_front_n_per_rad : v.cornering_stiffness_rear_n_per_rad;
  corner.longitudinal_stiffness_per_fz = v.longitudinal_stiffness;
  corner.nominal_load_n = fz0;
  const double tan_alpha = std::tan(alpha_rad);
  double fy = 0.0;
  for (int it = 0; it < 200; ++it) {
    const double ay = fy * l / (v.mass_kg * arm);
    const double d = share * v.mass_kg * ay * v.cg_height_m / track;
    const double next = tire_forces(v.tire, corner, fz0 - d, mu, 0.0, tan_alpha).fy_n +
                        tire_forces(v.tire, corner, fz0 + d, mu, 0.0, tan_alpha).fy_n;
    if (std::fabs(next - fy) < 1e-9 * (1.0 + std::fabs(next))) {
      fy = next;
      break;
    }
    fy = 0.5 * (fy + next);  // damped fixed point
  }
  return fy;
}

AxleCalibration calibrate_axle(const TruthVehicle& v, bool front, double mu) {
  AxleCalibration c;
  constexpr int kSteps = 6000;
  constexpr double kMax = 0.6;
  double best = 0.0;
  double best_alpha = 0.0;
  for (int i = 1; i <= kSteps; ++i) {
    const double a = kMax * i / kSteps;
    const double f = axle_steady_force(v, front, a, mu);
    if (f > best) {
      best = f;
      best_alpha = a;
    }
  }
  c.peak_force_n = best;
  c.peak_alpha_rad = best_alpha;
  // Bisection on the rising branch for F = peak / 2.
  double lo = 0.0;
  double hi = best_alpha;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (axle_steady_force(v, front, mid, mu) < 0.5 * best) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  c.half_alpha_rad = 0.5 * (lo + hi);
  const double c_axle = 2.0 * (front ? v.cornering_stiffness_front_n_per_rad
                                     : v.cornering_stiffness_rear_n_per_rad);
  c.half_peak_ratio = 0.5 * best / (c_axle * c.half_alpha_rad);
  c.peak_over_mu_fz = best / (mu * 2.0 * v.static_load_n(front));
  return c;
}

}  // namespace betamu::sim
