// The tire force law of the model: one type for every user (the observer's
// extended cornering powers, the lateral mu solution, the cornering-stiffness
// adaptation's inverse, the longitudinal mu-slip curve), so that a new law is
// one change here. Laws (params.hpp TireLaw, key tire.law):
//
//   arctan (Geng and Hori):  F = k_x (2/pi) mu F_z atan(pi C x / (2 mu F_z)),  x = alpha
//   brush, parabolic pressure: F = k_x mu F_z (3 t - 3 t^2 + t^3), t = C x / (3 mu F_z),
//                              x = tan(alpha), F = k_x mu F_z for t >= 1 (full sliding)
//
// Both are F = k_x P s(C x / P), P = mu F_z, with the shape s(w) of initial
// slope 1: one evaluation gives F, dF/dalpha and dF/dmu together (one atan
// or one tan per call). k_x = sqrt(1 - (F_x / (mu F_z))^2) is the friction
// ellipse. F here is the magnitude law, odd in alpha; the force on the car is
// -F(alpha) in ISO 8855 (a tire pushes against its slip).
//
// The physical peak. The brush law peaks at mu F_z (at the sliding slip
// alpha_sl = atan(3 mu F_z / C)): its mu is the road's peak friction. The
// arctan law's mu F_z is an asymptote that no finite slip reaches; its mu is
// converted with the ratio r of tire_law_peak_ratio: requiring the arctan
// force at the brush law's sliding slip (C alpha_sl = 3 mu_p F_z) to equal the
// peak mu_p F_z gives (2/pi) r atan(3 pi / (2 r)) = 1 for mu_model = r mu_p,
// independent of C and F_z: r = 1.18623. (The two laws then have the same
// initial slope and the same force at the sliding slip.)
#pragma once

#include "betamu/params.hpp"

namespace betamu::core {

inline constexpr float kTireMuMin = 0.05f;   ///< lower bound of mu in the tire model, 1
inline constexpr float kTireMuMax = 2.0f;    ///< upper bound, 1
inline constexpr float kTireFzMin_n = 1.0f;  ///< smallest load the model divides by, N
inline constexpr float kTireKxMin = 0.05f;   ///< k_x never falls below this, 1

/// The arctan law's mu for a physical peak of 1: (2/pi) r atan(3 pi/(2 r)) = 1 (header comment).
inline constexpr float kArctanPeakRatio = 1.18623f;

/// The secant F / (C x) at the brush law's sliding slip (t = 1): 1/3. Any
/// law's force at a secant this low is at (brush) or near its peak; used as
/// the model-independent "at or past the peak" criterion (docs/observer.md).
inline constexpr float kPeakSecant = 1.0f / 3.0f;

/// atan(z) in single precision without libm (the tire laws' one
/// transcendental, several dozen calls per period): a range reduction to
/// |r| <= tan(pi/8) and a degree-7 odd polynomial. Over all finite z,
/// |atan_approx(z) - atan(z)| <= kAtanApproxMaxError * |atan(z)|
/// (test tire.atan_approx_error_bound, against double atan); odd, exactly 0
/// at 0, monotone to the test's resolution, pi/2 at +inf, NaN for NaN.
float atan_approx(float z);
/// The relative error bound of atan_approx, 1: 2.5 float epsilons (the
/// polynomial's 7.9e-8 plus the rounding of its evaluation and reduction).
inline constexpr float kAtanApproxMaxError = 3.0e-7f;

/// One evaluation of the law.
struct TireForce {
  float force_n = 0.0f;      ///< F(alpha), N (odd in alpha)
  float dfdalpha_n = 0.0f;   ///< tangent dF/dalpha, N/rad (even, >= 0)
  float dfdmu_n = 0.0f;      ///< dF/dmu at fixed alpha, F_z, k_x, N (odd in alpha)
};

/// mu_model / mu_physical of a law (1 for a law that peaks at mu F_z).
float tire_law_peak_ratio(TireLaw law);
/// The law's mu parameter for a physical peak mu, and back.
float tire_model_mu(TireLaw law, float mu_physical);
float tire_physical_mu(TireLaw law, float mu_model);

/// Friction-ellipse factor k_x in [kTireKxMin, 1].
float friction_ellipse_factor(float fx_n, float mu, float fz_n);

/// The lateral law at slip angle alpha: force, tangent and mu sensitivity.
TireForce tire_force(TireLaw law, float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx);

/// Extended cornering power c'_p = F / alpha, N/rad, > 0; k_x C at alpha = 0.
float tire_cornering_power(TireLaw law, float alpha_rad, float c_n_per_rad, float mu, float fz_n,
                           float kx);
/// tire_cornering_power and |dF/dmu| (N, into dfdmu_abs_n) from one
/// evaluation (one atan for the arctan law instead of two calls' two).
float tire_cornering_power(TireLaw law, float alpha_rad, float c_n_per_rad, float mu, float fz_n,
                           float kx, float& dfdmu_abs_n);

/// The inverse: the slip angle (rad, ISO sign: the force on the car opposes
/// it) at which the law gives the force f_n on the car, |f| held below
/// 0.95 k_x mu F_z. Also an axle's (summed C and F_z, equal slip angles): C
/// and the peak both scale with F_z in the model.
float tire_slip_for_force(TireLaw law, float f_n, float c_n_per_rad, float mu, float fz_n, float kx);

/// The longitudinal mu-slip curve of the same law: rho(slip) = F_x / F_z
/// for peak parameter mu and initial slope k (the law with x = slip, C = k,
/// F_z = 1, k_x = 1; odd in slip), and d rho / d mu.
float tire_slip_curve(TireLaw law, float slip, float mu, float k);
float tire_slip_curve_mu_sensitivity(TireLaw law, float slip, float mu, float k);

// The arctan law through the former interface (kept for callers not yet
// passing a law).
float tire_lateral_force(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx);
float tire_cornering_power(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx);
float tire_tangent_stiffness(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx);
float tire_mu_sensitivity(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx);
float tire_slip_for_force(float f_n, float c_n_per_rad, float mu, float fz_n, float kx);

}  // namespace betamu::core
