#include "betamu/core/tire.hpp"

#include <cmath>

#include "betamu/core/math.hpp"

namespace betamu::core {
namespace {
struct Clean {
  float c, mu, fz, kx;
};
Clean clean(float c, float mu, float fz, float kx) {
  Clean r{};
  r.c = finite(c) ? maxf(c, 1.0f) : 1.0f;
  r.mu = finite(mu) ? clampf(mu, kTireMuMin, kTireMuMax) : kTireMuMin;
  r.fz = finite(fz) ? maxf(fz, kTireFzMin_n) : kTireFzMin_n;
  r.kx = finite(kx) ? clampf(kx, kTireKxMin, 1.0f) : kTireKxMin;
  return r;
}
float clean_alpha(float a) { return finite(a) ? clampf(a, -kPi * 0.5f, kPi * 0.5f) : 0.0f; }
}  // namespace

float friction_ellipse_factor(float fx_n, float mu, float fz_n) {
  const Clean k = clean(1.0f, mu, fz_n, 1.0f);
  if (!finite(fx_n)) {
    return kTireKxMin;
  }
  const float u = clampf(absf(fx_n) / (k.mu * k.fz), 0.0f, 1.0f);
  return clampf(std::sqrt(1.0f - u * u), kTireKxMin, 1.0f);
}

float tire_lateral_force(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx) {
  const Clean k = clean(c_n_per_rad, mu, fz_n, kx);
  const float a = clean_alpha(alpha_rad);
  const float peak = k.mu * k.fz;
  return k.kx * kTwoOverPi * peak * std::atan(kPi * k.c * a / (2.0f * peak));
}

float tire_cornering_power(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx) {
  const Clean k = clean(c_n_per_rad, mu, fz_n, kx);
  const float a = absf(clean_alpha(alpha_rad));
  const float peak = k.mu * k.fz;
  const float z = kPi * k.c * a / (2.0f * peak);
  if (z < 1.0e-3f) {
    // atan(z)/z = 1 - z^2/3 + O(z^4): the 0/0 at alpha = 0 has limit k_x C.
    return k.kx * k.c * (1.0f - z * z / 3.0f);
  }
  return k.kx * k.c * std::atan(z) / z;
}

float tire_tangent_stiffness(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx) {
  const Clean k = clean(c_n_per_rad, mu, fz_n, kx);
  const float a = clean_alpha(alpha_rad);
  const float z = kPi * k.c * a / (2.0f * k.mu * k.fz);
  return k.kx * k.c / (1.0f + z * z);
}

float tire_mu_sensitivity(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx) {
  const Clean k = clean(c_n_per_rad, mu, fz_n, kx);
  const float a = absf(clean_alpha(alpha_rad));
  const float z = kPi * k.c * a / (2.0f * k.mu * k.fz);
  // d/dmu [mu atan(x/mu)] = atan(z) - z/(1+z^2), z = x/mu; ~ 2 z^3/3 near 0.
  const float g = z < 1.0e-2f ? (2.0f / 3.0f) * z * z * z : std::atan(z) - z / (1.0f + z * z);
  return k.kx * kTwoOverPi * k.fz * maxf(g, 0.0f);
}

float tire_slip_for_force(float f_n, float c_n_per_rad, float mu, float fz_n, float kx) {
  const Clean k = clean(c_n_per_rad, mu, fz_n, kx);
  const float peak = k.mu * k.fz;
  const float u = clampf(f_n / (k.kx * peak), -0.95f, 0.95f);
  return -(2.0f * peak / (kPi * k.c)) * std::tan(0.5f * kPi * u);
}

}  // namespace betamu::core
