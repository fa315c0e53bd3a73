#include "betamu/core/tire.hpp"

#include <cmath>

#include "betamu/core/math.hpp"

namespace betamu::core {

using namespace tire_detail;  // clean, clean_alpha, shape (tire.hpp)

float tire_law_peak_ratio(TireLaw law) { return law == TireLaw::Arctan ? kArctanPeakRatio : 1.0f; }

float tire_model_mu(TireLaw law, float mu_physical) {
  return clampf(mu_physical * tire_law_peak_ratio(law), kTireMuMin, kTireMuMax);
}

float tire_physical_mu(TireLaw law, float mu_model) { return mu_model / tire_law_peak_ratio(law); }

float tire_cornering_power(TireLaw law, float alpha_rad, float c_n_per_rad, float mu, float fz_n,
                           float kx) {
  const Clean k = clean(c_n_per_rad, mu, fz_n, kx);
  const float a = absf(clean_alpha(alpha_rad));
  const float peak = k.mu * k.fz;
  if (law == TireLaw::Brush) {
    // F / alpha = k_x C (tan(a)/a) (1 - t + t^2/3) below sliding: no 0/0.
    const float x = std::tan(a);
    const float t = k.c * x / (3.0f * peak);
    if (t >= 1.0f) {
      return k.kx * peak / a;
    }
    const float ta = a < 1.0e-3f ? 1.0f + a * a / 3.0f : x / a;
    return k.kx * k.c * ta * (1.0f - t + t * t / 3.0f);
  }
  const float z = kPi * k.c * a / (2.0f * peak);
  if (z < 1.0e-3f) {
    // atan(z)/z = 1 - z^2/3 + O(z^4): the 0/0 at alpha = 0 has limit k_x C.
    return k.kx * k.c * (1.0f - z * z / 3.0f);
  }
  return k.kx * k.c * atan_approx(z) / z;
}

float tire_cornering_power(TireLaw law, float alpha_rad, float c_n_per_rad, float mu, float fz_n,
                           float kx, float& dfdmu_abs_n) {
  if (law == TireLaw::Brush) {
    dfdmu_abs_n = absf(tire_force(law, alpha_rad, c_n_per_rad, mu, fz_n, kx).dfdmu_n);
    return tire_cornering_power(law, alpha_rad, c_n_per_rad, mu, fz_n, kx);
  }
  const Clean k = clean(c_n_per_rad, mu, fz_n, kx);
  const float a = absf(clean_alpha(alpha_rad));
  const float peak = k.mu * k.fz;
  // z as tire_force's shape() forms it: |dF/dmu| = k_x F_z m(z) is then
  // tire_force's to the bit, c'_p tire_cornering_power's to its rounding.
  const float z = 0.5f * kPi * (k.c * a / peak);
  const float series_m = kTwoOverPi * ((2.0f / 3.0f) * z * z * z);  // m(z) below z = 1e-2 (shape())
  if (z < 1.0e-3f) {
    dfdmu_abs_n = k.kx * k.fz * series_m;
    return k.kx * k.c * (1.0f - z * z / 3.0f);
  }
  const float at = atan_approx(z);
  const float ds = 1.0f / (1.0f + z * z);
  dfdmu_abs_n = k.kx * k.fz * (z < 1.0e-2f ? series_m : kTwoOverPi * maxf(at - z * ds, 0.0f));
  return k.kx * k.c * at / z;
}

float tire_slip_for_force(TireLaw law, float f_n, float c_n_per_rad, float mu, float fz_n, float kx) {
  const Clean k = clean(c_n_per_rad, mu, fz_n, kx);
  const float peak = k.mu * k.fz;
  const float u = clampf(finite(f_n) ? f_n / (k.kx * peak) : 0.0f, -0.95f, 0.95f);
  if (law == TireLaw::Brush) {
    // 1 - (1 - t)^3 = |u|  ->  t = 1 - cbrt(1 - |u|); tan(alpha) = 3 P t / C.
    const float t = 1.0f - std::cbrt(1.0f - absf(u));
    return -signf(u) * atan_approx(3.0f * peak * t / k.c);
  }
  return -(2.0f * peak / (kPi * k.c)) * std::tan(0.5f * kPi * u);
}

float tire_slip_curve(TireLaw law, float slip, float mu, float k) {
  return tire_slip_curve_point(law, slip, mu, k).rho;
}

float tire_slip_curve_mu_sensitivity(TireLaw law, float slip, float mu, float k) {
  return tire_slip_curve_point(law, slip, mu, k).drho_dmu;
}

float tire_lateral_force(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx) {
  return tire_force(TireLaw::Arctan, alpha_rad, c_n_per_rad, mu, fz_n, kx).force_n;
}

float tire_cornering_power(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx) {
  return tire_cornering_power(TireLaw::Arctan, alpha_rad, c_n_per_rad, mu, fz_n, kx);
}

float tire_tangent_stiffness(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx) {
  return tire_force(TireLaw::Arctan, alpha_rad, c_n_per_rad, mu, fz_n, kx).dfdalpha_n;
}

float tire_mu_sensitivity(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx) {
  return absf(tire_force(TireLaw::Arctan, alpha_rad, c_n_per_rad, mu, fz_n, kx).dfdmu_n);
}

float tire_slip_for_force(float f_n, float c_n_per_rad, float mu, float fz_n, float kx) {
  return tire_slip_for_force(TireLaw::Arctan, f_n, c_n_per_rad, mu, fz_n, kx);
}

}  // namespace betamu::core
