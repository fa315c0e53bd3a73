// Calibration measurement of the truth tires (docs/simulator.md, "Calibration"):
// the steady-state lateral characteristic of one axle, with the lateral load
// transfer its own force causes, and the shape figure F_y / (C alpha) at half
// its peak force (C: the axle's cornering stiffness at alpha -> 0).
#pragma once

#include "betamu/sim/vehicle_model.hpp"

namespace betamu::sim {

struct AxleCalibration {
  double peak_force_n = 0.0;        ///< maximum of F_y over alpha, N
  double peak_alpha_rad = 0.0;      ///< slip angle of the peak, rad
  double half_alpha_rad = 0.0;      ///< slip angle where F_y = peak / 2 (rising branch), rad
  double half_peak_ratio = 0.0;     ///< (peak / 2) / (C_axle * half_alpha), 1
  double peak_over_mu_fz = 0.0;     ///< peak / (mu * static axle load), 1
};

/// Steady-state axle force at slip angle alpha (pure lateral slip, road mu),
/// including the lateral load transfer of steady cornering on that axle's force.
double axle_steady_force(const TruthVehicle& v, bool front, double alpha_rad, double mu);

/// Sweeps alpha from 0 to 0.6 rad and measures the axle's shape figures.
AxleCalibration calibrate_axle(const TruthVehicle& v, bool front, double mu = 1.0);

}  // namespace betamu::sim
