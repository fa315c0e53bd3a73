// The truth vehicle: a planar two-track model with four wheels, in-wheel motor
// torque, quasi-static load transfer and the truth tires (docs/simulator.md).
// Double precision; host only. Shares nothing with the observer's equations.
#pragma once

#include <array>
#include <cstddef>

#include "betamu/params.hpp"
#include "betamu/sim/tire.hpp"

namespace betamu::sim {

inline constexpr double kGravity = 9.80665;  ///< m/s^2

/// Wheel index: front left, front right, rear left, rear right.
enum Wheel : std::size_t { FL = 0, FR = 1, RL = 2, RR = 3 };
inline constexpr std::size_t kWheels = 4;

/// Chassis, resistance and tire-dynamics values of the truth that are not in
/// the vehicle file (each with a documented default).
struct ChassisConfig {
  double roll_stiffness_front_share = 0.55;  ///< share of lateral load transfer on the front axle, 1
  double load_transfer_time_constant_s = 0.03;  ///< lag of the quasi-static load transfer, s
  double rolling_resistance = 0.012;   ///< rolling-resistance coefficient f_r, 1
  double drag_area_m2 = 0.6;           ///< c_d A, m^2
  double air_density_kgpm3 = 1.2;      ///< rho, kg/m^3
  double relaxation_length_m = 0.15;   ///< longitudinal relaxation length sigma_x, m
  double slip_damping_s = 0.007;       ///< tau_d: carcass damping, F ~ u + tau_d du/dt, s
  double low_speed_mps = 1.0;          ///< v_eps: slip-angle regularisation speed, m/s
  double rolling_resistance_speed_radps = 1.0;  ///< omega_0 of the tanh on the rolling resistance, rad/s
  /// K_phi: body roll angle per g of lateral specific force, deg/g (0: the body, and the
  /// IMU on it, stay parallel to the road). phi = K_phi f_y,f / g with the lagged f_y.
  double roll_gradient_deg_per_g = 0.0;
};

/// The truth vehicle in double precision (vehicle file plus the scenario's truth overrides).
/// The vehicle file's values come from truth_from_params (0 until then).
struct TruthVehicle {
  double mass_kg = 0.0;
  double yaw_inertia_kgm2 = 0.0;
  double lf_m = 0.0;
  double lr_m = 0.0;
  double track_front_m = 0.0;
  double track_rear_m = 0.0;
  double cg_height_m = 0.0;
  double steering_ratio = 0.0;
  double wheel_radius_m = 0.0;
  double wheel_inertia_kgm2 = 0.0;
  double motor_torque_constant_nm_per_a = 0.0;
  double cornering_stiffness_front_n_per_rad = 0.0;  ///< one tire at static load
  double cornering_stiffness_rear_n_per_rad = 0.0;   ///< one tire at static load
  double longitudinal_stiffness = 0.0;               ///< C_kappa / F_z
  ChassisConfig chassis;
  TireCoefficients tire;

  double wheelbase_m() const { return lf_m + lr_m; }
  /// Static load of one tire of the front (or rear) axle, N.
  double static_load_n(bool front) const;
  /// m + sum J_w / r^2: the mass a drive force accelerates, kg.
  double effective_mass_kg() const;
};

/// Builds the truth from the vehicle file's parameters (before overrides of the scenario).
TruthVehicle truth_from_params(const Params& p);

/// State vector. Index names below.
enum StateIndex : std::size_t {
  kVx = 0,   ///< longitudinal speed at the CG, body frame, m/s
  kVy,       ///< lateral speed at the CG, body frame, m/s
  kR,        ///< yaw rate, rad/s
  kX,        ///< position, earth frame, m
  kY,        ///< position, earth frame, m
  kPsi,      ///< heading, rad
  kDist,     ///< distance travelled by the CG, m
  kOmega0,   ///< wheel angular speeds FL, FR, RL, RR (4), rad/s
  kU0 = kOmega0 + kWheels,  ///< longitudinal tire deflections (4), m
  kAxF = kU0 + kWheels,     ///< lagged a_x for the load transfer, m/s^2
  kAyF,                     ///< lagged a_y for the load transfer, m/s^2
  kStateSize
};
using State = std::array<double, kStateSize>;

/// Inputs held over one integration step.
struct Inputs {
  double road_wheel_angle_rad = 0.0;              ///< delta of both front wheels, rad
  std::array<double, kWheels> torque_nm = {};     ///< wheel torque, N m, + drives forward
  std::array<double, kWheels> mu_road = {1.0, 1.0, 1.0, 1.0};  ///< road friction each wheel sees
  double bank_rad = 0.0;   ///< road bank across the path, rad; + = the left side lower (gravity pulls to +y)
  double grade_rad = 0.0;  ///< road grade along the path, rad; + = uphill (gravity pulls to -x)
};

/// Gravity in the road-aligned frame (x along the path in the road plane, y
/// across it, z normal to it), m/s^2: g_x = -g sin(grade), g_y = g sin(bank)
/// cos(grade), g_n = g cos(bank) cos(grade) (the normal component, pressing the
/// car onto the road). Exactly (0, 0, g) on a flat road.
struct RoadGravity {
  double gx = 0.0;
  double gy = 0.0;
  double gn = kGravity;
};
RoadGravity road_gravity(double bank_rad, double grade_rad);

/// Everything derived from a state and its inputs (the truth outputs).
struct Outputs {
  double ax_mps2 = 0.0;   ///< a_x = dv_x/dt - v_y r (kinematic), m/s^2
  double ay_mps2 = 0.0;   ///< a_y = dv_y/dt + v_x r (kinematic), m/s^2
  double fx_spec_mps2 = 0.0;  ///< specific force along x: (sum F_X - F_drag) / m = a_x - g_x, m/s^2
  double fy_spec_mps2 = 0.0;  ///< specific force along y: sum F_Y / m = a_y - g_y, m/s^2
  double roll_rad = 0.0;      ///< body roll angle phi (+ = right side down, ISO 8855), rad
  double imu_ax_mps2 = 0.0;   ///< what a body-fixed accelerometer at the CG reads along x, m/s^2
  double imu_ay_mps2 = 0.0;   ///< ... along y: f_y cos(phi) + g_n sin(phi), m/s^2
  std::array<double, 2> utilisation = {};  ///< per axle (front, rear): sum |F_i| / sum mu(F_z,i) F_z,i, 1
  std::array<double, kWheels> peak_ratio = {};  ///< normalised slip / its peak value (tire.hpp), 1
  double yaw_moment_nm = 0.0;       ///< total yaw moment about the CG, N m
  double direct_yaw_moment_nm = 0.0;  ///< N: yaw moment of the tires' longitudinal forces, N m
  double drag_n = 0.0;              ///< aerodynamic drag, N
  std::array<double, kWheels> fz_n = {};      ///< vertical loads, N
  std::array<double, kWheels> fx_n = {};      ///< longitudinal tire forces, wheel frame, N
  std::array<double, kWheels> fy_n = {};      ///< lateral tire forces, wheel frame, N
  std::array<double, kWheels> slip_ratio = {};  ///< slip ratio the tire works at (relaxed), 1
  std::array<double, kWheels> slip_angle_rad = {};  ///< tire slip angles, rad
  std::array<double, kWheels> peak_force_n = {};   ///< mu(F_z) F_z, N
};

/// Right-hand side of the equations of motion; fills out when not null.
void derivatives(const TruthVehicle& v, const State& x, const Inputs& in, State& dx,
                 Outputs* out);

/// One classical Runge-Kutta (RK4) step of dt_s with inputs held.
void rk4_step(const TruthVehicle& v, State& x, const Inputs& in, double dt_s);

/// State of a vehicle rolling straight at speed_mps with free-rolling wheels
/// and the static tire deflection of steady rolling.
State rolling_state(const TruthVehicle& v, double speed_mps);

}  // namespace betamu::sim
