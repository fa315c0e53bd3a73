// Truth tire models: brush and magic formula with combined slip (docs/simulator.md).
#include "betamu/sim/tire.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace betamu::sim {

double cornering_stiffness(const TireCoefficients& c, const TireCorner& corner, double fz_n) {
  if (fz_n <= 0.0 || corner.nominal_load_n <= 0.0) return 0.0;
  const double n = fz_n / corner.nominal_load_n;
  const double value =
      corner.cornering_stiffness_n_per_rad * n * (1.0 + c.stiffness_load_sensitivity * (1.0 - n));
  return std::max(value, 0.0);
}

double peak_mu(const TireCoefficients& c, const TireCorner& corner, double fz_n, double mu_road) {
  if (corner.nominal_load_n <= 0.0) return mu_road;
  const double n = std::max(fz_n, 0.0) / corner.nominal_load_n;
  // Bounded below so that a wheel with a huge load still has some grip.
  const double factor = std::max(1.0 - c.mu_load_sensitivity * (n - 1.0), 0.2);
  return mu_road * factor;
}

namespace {

double magic(double s, double shape_c, double curvature_e) {
  const double b = 1.0 / shape_c;  // B C D = 1 with D = 1: slope 1 at s = 0
  const double x = b * s;
  return std::sin(shape_c * std::atan(x - curvature_e * (x - std::atan(x))));
}

}  // namespace

double shape(const TireCoefficients& c, double s, bool lateral) {
  if (s <= 0.0) return 0.0;
  if (c.model == TireModel::Brush) {
    if (s >= 3.0) return 1.0;
    const double u = 1.0 - s / 3.0;
    return 1.0 - u * u * u;
  }
  return lateral ? magic(s, c.mf_shape_lateral, c.mf_curvature_lateral)
                 : magic(s, c.mf_shape_longitudinal, c.mf_curvature_longitudinal);
}

double peak_slip(const TireCoefficients& c, bool lateral) {
  if (c.model == TireModel::Brush) return 3.0;
  const double shape_c = lateral ? c.mf_shape_lateral : c.mf_shape_longitudinal;
  const double e = lateral ? c.mf_curvature_lateral : c.mf_curvature_longitudinal;
  if (!(shape_c > 1.0)) return std::numeric_limits<double>::infinity();
  // Peak where C atan(phi) = pi/2: phi(x) = x - E (x - atan x) = tan(pi / (2 C)),
  // x = B s; phi is increasing for E <= 1 (phi' = 1 - E x^2 / (1 + x^2) > 0), so
  // bisection on x finds the one root.
  const double target = std::tan(1.5707963267948966 / shape_c);
  auto phi = [e](double x) { return x - e * (x - std::atan(x)); };
  double lo = 0.0;
  double hi = 1.0;
  for (int i = 0; i < 200 && phi(hi) < target; ++i) hi *= 2.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (phi(mid) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi) * shape_c;  // s = x / B = x C
}

double peak_ratio(const TireCoefficients& c, const TireForces& f) {
  const double s2 = f.slip_x * f.slip_x + f.slip_y * f.slip_y;
  if (!(s2 > 0.0)) return 0.0;
  const double px = peak_slip(c, false);
  const double py = peak_slip(c, true);
  if (!std::isfinite(px) || !std::isfinite(py)) return 0.0;
  const double s_peak = (f.slip_x * f.slip_x * px + f.slip_y * f.slip_y * py) / s2;
  return std::sqrt(s2) / s_peak;
}

TireForces tire_forces(const TireCoefficients& c, const TireCorner& corner, double fz_n,
                       double mu_road, double kappa, double tan_alpha) {
  TireForces out;
  if (!(fz_n > 0.0) || !(mu_road > 0.0)) return out;
  const double mu = peak_mu(c, corner, fz_n, mu_road);
  const double f_max = mu * fz_n;
  const double c_alpha = cornering_stiffness(c, corner, fz_n);
  const double c_kappa = corner.longitudinal_stiffness_per_fz * fz_n;
  out.peak_force_n = f_max;
  out.cornering_stiffness_n_per_rad = c_alpha;
  // Normalised slips: s = 1 where the linear force reaches F_max.
  const double sx = c_kappa * kappa / f_max;
  const double sy = c_alpha * tan_alpha / f_max;
  const double s = std::hypot(sx, sy);
  if (s < 1e-9) {
    out.slip_x = sx;
    out.slip_y = sy;
    out.fx_n = f_max * sx;
    out.fy_n = f_max * sy;
    return out;
  }
  // Similarity method: the resultant slip drives each direction's pure-slip
  // curve; the force points along the slip vector (brush: friction circle).
  out.slip_x = sx;
  out.slip_y = sy;
  out.fx_n = f_max * shape(c, s, false) * sx / s;
  out.fy_n = f_max * shape(c, s, true) * sy / s;
  return out;
}

}  // namespace betamu::sim
