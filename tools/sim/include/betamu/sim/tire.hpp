// Truth tire models of the simulator (docs/simulator.md, "Tires").
//
// Two models, both with combined slip, load-dependent cornering stiffness and
// load-dependent peak friction:
//  - Brush: the theoretical brush model with a parabolic pressure distribution,
//    F/F_max = 1 - (1 - s/3)^3 for s < 3, else 1 (s: normalised slip).
//  - MagicFormula: Pacejka's sine(C atan(B s - E (B s - atan B s))), with its own
//    shape factor C and curvature E for the lateral and the longitudinal direction.
// These are the simulator's own equations; they share nothing with the
// observer's arctan tire model (firmware/core).
#pragma once

namespace betamu::sim {

enum class TireModel { Brush, MagicFormula };

/// Shape and load-sensitivity coefficients of the truth tire (per scenario).
struct TireCoefficients {
  TireModel model = TireModel::Brush;
  /// q_c: C_alpha(F_z) = C0 (F_z/F_z0) (1 + q_c (1 - F_z/F_z0)); degressive in load, 1.
  double stiffness_load_sensitivity = 0.15;
  /// q_mu: mu(F_z) = mu_road (1 - q_mu (F_z/F_z0 - 1)), 1.
  double mu_load_sensitivity = 0.10;
  double mf_shape_lateral = 1.3;        ///< magic formula C_y, 1
  double mf_shape_longitudinal = 1.65;  ///< magic formula C_x, 1
  double mf_curvature_lateral = 0.0;    ///< magic formula E_y, 1 (E <= 1)
  double mf_curvature_longitudinal = 0.0;  ///< magic formula E_x, 1
};

/// One tire at its corner: nominal values at the static load F_z0 (the truth
/// vehicle's, TruthVehicle; 0 until set).
struct TireCorner {
  double cornering_stiffness_n_per_rad = 0.0;  ///< C0 at F_z0, N/rad
  double longitudinal_stiffness_per_fz = 0.0;  ///< C_kappa / F_z, 1
  double nominal_load_n = 0.0;                 ///< F_z0, N
};

struct TireForces {
  double fx_n = 0.0;              ///< longitudinal force in the wheel frame, N
  double fy_n = 0.0;              ///< lateral force in the wheel frame, N
  double peak_force_n = 0.0;      ///< mu(F_z) F_z, N
  double cornering_stiffness_n_per_rad = 0.0;  ///< C_alpha(F_z), N/rad
  double slip_x = 0.0;            ///< normalised longitudinal slip s_x = C_kappa kappa / (mu F_z), 1
  double slip_y = 0.0;            ///< normalised lateral slip s_y = C_alpha tan(alpha) / (mu F_z), 1
};

/// Load-dependent cornering stiffness C_alpha(F_z), N/rad (>= 0).
double cornering_stiffness(const TireCoefficients& c, const TireCorner& corner, double fz_n);
/// Load-dependent peak friction coefficient mu(F_z) on a road of mu_road (at nominal load).
double peak_mu(const TireCoefficients& c, const TireCorner& corner, double fz_n, double mu_road);

/// Normalised shape F/F_max of the pure-slip curve of normalised slip s >= 0
/// (slope 1 at s = 0). lateral selects the lateral MF coefficients.
double shape(const TireCoefficients& c, double s, bool lateral);

/// Normalised slip s* >= 0 at which the pure-slip shape reaches its maximum 1
/// (brush: 3; magic formula: the s where C atan(B s - E (B s - atan B s)) = pi/2;
/// infinity when the shape has no finite peak, C <= 1).
double peak_slip(const TireCoefficients& c, bool lateral);

/// Where a tire works relative to its force peak: s / s*_combined with the
/// normalised slips of f, s*_combined = (s_x^2 s*_x + s_y^2 s*_y) / s^2 (the
/// pure-slip peaks weighted by the slip direction); 1 at the peak, > 1 past it,
/// 0 without slip or without a finite peak.
double peak_ratio(const TireCoefficients& c, const TireForces& f);

/// Combined-slip forces of one tire.
/// kappa: practical longitudinal slip ratio, 1; tan_alpha: tan of the slip angle
/// (positive gives positive F_y, ISO 8855); fz_n: vertical load, N; mu_road: road
/// friction at nominal load, 1.
TireForces tire_forces(const TireCoefficients& c, const TireCorner& corner, double fz_n,
                       double mu_road, double kappa, double tan_alpha);

}  // namespace betamu::sim
