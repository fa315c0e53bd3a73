// Truth tire models: brush and magic formula with combined slip (docs/simulator.md).
#include "betamu/sim/tire.hpp"

#include <algorithm>
#include <cmath>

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
    out.fx_n = f_max * sx;
    out.fy_n = f_max * sy;
    return out;
  }
  // Similarity method: the resultant slip drives each direction's pure-slip
  // curve; the force points along the slip vector (brush: friction circle).
  out.fx_n = f_max * shape(c, s, false) * sx / s;
  out.fy_n = f_max * shape(c, s, true) * sy / s;
  return out;
}

}  // namespace betamu::sim
