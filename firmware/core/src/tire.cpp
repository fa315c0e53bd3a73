#include "betamu/core/tire.hpp"

#include <cmath>

#include "betamu/core/math.hpp"

namespace betamu::core {

float atan_approx(float z) {
  // atan|z| = off + atan r with |r| <= tan(pi/8) (one division, no branch):
  // r = -1/|z|, off = pi/2 above tan(3 pi/8); r = (|z| - 1)/(|z| + 1),
  // off = pi/4 above tan(pi/8); else r = |z|, off = 0. On |r| <= tan(pi/8)
  // atan r = r + r^3 q(r^2), q the degree-3 Chebyshev fit of
  // (atan x - x)/x^3 in t = x^2 over [0, tan^2(pi/8)] (max deviation
  // 4.6e-7 in q, 7.9e-8 relative in atan r); the rest is float rounding.
  // Bound in kAtanApproxMaxError (tire.hpp).
  const float a = absf(z);
  const bool big = a > 2.41421356f;   // tan(3 pi / 8)
  const bool mid = a > 0.414213562f;  // tan(pi / 8)
  const float num = big ? -1.0f : (mid ? a - 1.0f : a);
  const float den = big ? a : (mid ? a + 1.0f : 1.0f);
  const float off = big ? 0.5f * kPi : (mid ? 0.25f * kPi : 0.0f);
  const float r = num / den;
  const float t = r * r;
  const float q = ((0.0852049204f * t - 0.140241428f) * t + 0.199912377f) * t - 0.333332866f;
  const float y = off + (r + r * t * q);
  return z < 0.0f ? -y : y;
}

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
/// Slip angles beyond +-1.5 rad (86 deg) are clamped: tan(alpha) of the
/// brush law stays finite, and no tire model is meant for them.
constexpr float kAlphaMax_rad = 1.5f;
float clean_alpha(float a) { return finite(a) ? clampf(a, -kAlphaMax_rad, kAlphaMax_rad) : 0.0f; }

/// The law's shape s(w), w = C x / P >= 0, with s(0) = 0, s'(0) = 1, and
/// m(w) = s - w s' (d F / d P per k_x at fixed x: the mu sensitivity).
struct Shape {
  float s, ds, m;
};
Shape shape(TireLaw law, float w) {
  Shape r{};
  if (law == TireLaw::Brush) {
    const float t = w * (1.0f / 3.0f);
    if (t >= 1.0f) {
      r.s = 1.0f;
      r.ds = 0.0f;
      r.m = 1.0f;
      return r;
    }
    const float u = 1.0f - t;
    r.s = t * (3.0f - 3.0f * t + t * t);  // 3t - 3t^2 + t^3 = 1 - (1-t)^3 (no cancellation)
    r.ds = u * u;                    // d/dw: 3 (1-t)^2 / 3
    r.m = t * t * (3.0f - 2.0f * t);  // s - w s' = 3t^2 - 2t^3
    return r;
  }
  const float z = 0.5f * kPi * w;
  const float at = atan_approx(z);
  r.s = kTwoOverPi * at;
  r.ds = 1.0f / (1.0f + z * z);
  // s - w s' = (2/pi)(atan z - z/(1+z^2)); ~ (2/pi)(2/3) z^3 near 0 (cancellation).
  r.m = kTwoOverPi * (z < 1.0e-2f ? (2.0f / 3.0f) * z * z * z : maxf(at - z * r.ds, 0.0f));
  return r;
}
}  // namespace

float tire_law_peak_ratio(TireLaw law) { return law == TireLaw::Arctan ? kArctanPeakRatio : 1.0f; }

float tire_model_mu(TireLaw law, float mu_physical) {
  return clampf(mu_physical * tire_law_peak_ratio(law), kTireMuMin, kTireMuMax);
}

float tire_physical_mu(TireLaw law, float mu_model) { return mu_model / tire_law_peak_ratio(law); }

float friction_ellipse_factor(float fx_n, float mu, float fz_n) {
  const Clean k = clean(1.0f, mu, fz_n, 1.0f);
  if (!finite(fx_n)) {
    return kTireKxMin;
  }
  const float u = clampf(absf(fx_n) / (k.mu * k.fz), 0.0f, 1.0f);
  return clampf(std::sqrt(1.0f - u * u), kTireKxMin, 1.0f);
}

TireForce tire_force(TireLaw law, float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx) {
  const Clean k = clean(c_n_per_rad, mu, fz_n, kx);
  const float a = clean_alpha(alpha_rad);
  float x = a;
  float dxda = 1.0f;
  if (law == TireLaw::Brush) {
    x = std::tan(a);
    dxda = 1.0f + x * x;
  }
  const float peak = k.mu * k.fz;
  const Shape sh = shape(law, k.c * absf(x) / peak);
  const float sg = signf(a);
  TireForce r;
  r.force_n = sg * k.kx * peak * sh.s;
  r.dfdalpha_n = k.kx * k.c * sh.ds * dxda;
  r.dfdmu_n = sg * k.kx * k.fz * sh.m;
  return r;
}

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
  if (!finite(slip)) {
    return 0.0f;
  }
  const float m = finite(mu) ? clampf(mu, kTireMuMin, kTireMuMax) : kTireMuMin;
  const float kk = finite(k) ? maxf(k, 1.0e-3f) : 1.0e-3f;
  return signf(slip) * m * shape(law, kk * absf(slip) / m).s;
}

float tire_slip_curve_mu_sensitivity(TireLaw law, float slip, float mu, float k) {
  if (!finite(slip)) {
    return 0.0f;
  }
  const float m = finite(mu) ? clampf(mu, kTireMuMin, kTireMuMax) : kTireMuMin;
  const float kk = finite(k) ? maxf(k, 1.0e-3f) : 1.0e-3f;
  return shape(law, kk * absf(slip) / m).m;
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
