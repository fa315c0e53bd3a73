// Per-tire arctan model of Geng and Hori:
//   F_y = k_x (2/pi) mu F_z atan(pi C alpha / (2 mu F_z)),
//   k_x = sqrt(1 - (F_x / (mu F_z))^2)   (friction ellipse),
// and the extended cornering power c'_p = F_y / alpha with its limit k_x C at
// alpha = 0. F_y here is the magnitude law, odd in alpha; the force on the car
// is -F_y(alpha) in ISO 8855 (a tire pushes against its slip).
#pragma once

namespace betamu::core {

inline constexpr float kTireMuMin = 0.05f;   ///< lower bound of mu in the tire model, 1
inline constexpr float kTireMuMax = 2.0f;    ///< upper bound, 1
inline constexpr float kTireFzMin_n = 1.0f;  ///< smallest load the model divides by, N
inline constexpr float kTireKxMin = 0.05f;   ///< k_x never falls below this, 1

/// Friction-ellipse factor k_x in [kTireKxMin, 1].
float friction_ellipse_factor(float fx_n, float mu, float fz_n);

/// Lateral force law F_y(alpha), N (odd in alpha, |F_y| <= k_x mu F_z).
float tire_lateral_force(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx);

/// Extended cornering power c'_p = F_y / alpha, N/rad, > 0; k_x C at alpha = 0.
float tire_cornering_power(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx);

/// Tangent stiffness dF_y/dalpha = k_x C / (1 + z^2), z = pi C alpha / (2 mu F_z), N/rad.
float tire_tangent_stiffness(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx);

/// d|F_y|/d mu at fixed alpha, F_z, k_x: N per unit mu (>= 0).
float tire_mu_sensitivity(float alpha_rad, float c_n_per_rad, float mu, float fz_n, float kx);

/// The inverse: the slip angle (rad, ISO sign: the force on the car opposes
/// it) at which the law gives the force f_n on the car,
/// alpha = -(2 mu F_z / (pi C)) tan(pi f / (2 k_x mu F_z)), |f| held below
/// 0.95 k_x mu F_z. Also an axle's (summed C and F_z, equal slip angles): C
/// and the peak both scale with F_z in the model.
float tire_slip_for_force(float f_n, float c_n_per_rad, float mu, float fz_n, float kx);

}  // namespace betamu::core
