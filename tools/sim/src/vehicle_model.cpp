// Planar two-track truth model (docs/simulator.md, "Vehicle model").
#include "betamu/sim/vehicle_model.hpp"

#include <algorithm>
#include <cmath>

namespace betamu::sim {

double TruthVehicle::static_load_n(bool front) const {
  const double l = wheelbase_m();
  return mass_kg * kGravity * (front ? lr_m : lf_m) / (2.0 * l);
}

double TruthVehicle::effective_mass_kg() const {
  return mass_kg + 4.0 * wheel_inertia_kgm2 / (wheel_radius_m * wheel_radius_m);
}

TruthVehicle truth_from_params(const Params& p) {
  TruthVehicle v;
  v.mass_kg = p.vehicle.mass_kg;
  v.yaw_inertia_kgm2 = p.vehicle.yaw_inertia_kgm2;
  v.lf_m = p.vehicle.cg_to_front_axle_m;
  v.lr_m = p.vehicle.cg_to_rear_axle_m;
  v.track_front_m = p.vehicle.track_front_m;
  v.track_rear_m = p.vehicle.track_rear_m;
  v.cg_height_m = p.vehicle.cg_height_m;
  v.steering_ratio = p.vehicle.steering_ratio;
  v.wheel_radius_m = p.wheel.radius_m;
  v.wheel_inertia_kgm2 = p.wheel.inertia_kgm2;
  v.motor_torque_constant_nm_per_a = p.wheel.motor_torque_constant_nm_per_a;
  v.cornering_stiffness_front_n_per_rad = p.tire.cornering_stiffness_front_n_per_rad;
  v.cornering_stiffness_rear_n_per_rad = p.tire.cornering_stiffness_rear_n_per_rad;
  v.longitudinal_stiffness = p.tire.longitudinal_stiffness;
  return v;
}

RoadGravity road_gravity(double bank_rad, double grade_rad) {
  RoadGravity g;
  if (bank_rad == 0.0 && grade_rad == 0.0) return g;  // exactly (0, 0, g): flat runs unchanged
  g.gx = -kGravity * std::sin(grade_rad);
  g.gy = kGravity * std::sin(bank_rad) * std::cos(grade_rad);
  g.gn = kGravity * std::cos(bank_rad) * std::cos(grade_rad);
  return g;
}

void derivatives(const TruthVehicle& v, const State& x, const Inputs& in, State& dx,
                 Outputs* out) {
  const ChassisConfig& ch = v.chassis;
  const double vx = x[kVx];
  const double vy = x[kVy];
  const double r = x[kR];
  const double l = v.wheelbase_m();
  const double m = v.mass_kg;
  const double h = v.cg_height_m;

  // Quasi-static load transfer from the lagged specific forces (what the tires
  // push the body with: a minus gravity's in-plane component), on the static
  // loads of gravity's normal component.
  const RoadGravity grav = road_gravity(in.bank_rad, in.grade_rad);
  const double fz_f0 = v.static_load_n(true);  // tire nominal loads (flat road)
  const double fz_r0 = v.static_load_n(false);
  const double normal = grav.gn / kGravity;     // 1 on a flat road
  const double fz_f_static = normal == 1.0 ? fz_f0 : fz_f0 * normal;
  const double fz_r_static = normal == 1.0 ? fz_r0 : fz_r0 * normal;
  const double d_long = m * x[kAxF] * h / l / 2.0;  // per wheel, to the rear under traction
  const double d_lat_f = ch.roll_stiffness_front_share * m * x[kAyF] * h / v.track_front_m;
  const double d_lat_r = (1.0 - ch.roll_stiffness_front_share) * m * x[kAyF] * h / v.track_rear_m;
  // a_y > 0 (left turn): the right (outer) wheels gain load.
  std::array<double, kWheels> fz = {fz_f_static - d_long - d_lat_f, fz_f_static - d_long + d_lat_f,
                                    fz_r_static + d_long - d_lat_r, fz_r_static + d_long + d_lat_r};
  for (double& f : fz) f = std::max(f, 0.0);

  const std::array<double, kWheels> px = {v.lf_m, v.lf_m, -v.lr_m, -v.lr_m};
  const std::array<double, kWheels> py = {0.5 * v.track_front_m, -0.5 * v.track_front_m,
                                          0.5 * v.track_rear_m, -0.5 * v.track_rear_m};
  const double delta = in.road_wheel_angle_rad;
  const double cd = std::cos(delta);
  const double sd = std::sin(delta);

  double sum_fx = 0.0;
  double sum_fy = 0.0;
  double mz = 0.0;
  double n_direct = 0.0;
  std::array<double, 2> axle_force = {};  // sum of |F| per axle, N
  std::array<double, 2> axle_peak = {};   // sum of mu(F_z) F_z per axle, N
  const double sigma = ch.relaxation_length_m;
  const double rw = v.wheel_radius_m;

  for (std::size_t i = 0; i < kWheels; ++i) {
    const bool front = i < 2;
    const double c = front ? cd : 1.0;
    const double s = front ? sd : 0.0;
    // Contact-point velocity in the body frame, then in the wheel frame.
    const double vbx = vx - r * py[i];
    const double vby = vy + r * px[i];
    const double vcx = vbx * c + vby * s;
    const double vcy = -vbx * s + vby * c;
    const double tan_alpha = -vcy / std::max(std::fabs(vcx), ch.low_speed_mps);
    // Longitudinal slip with relaxation: sigma du/dt = sigma (r w - v_cx) - |v_cx| u.
    const double omega = x[kOmega0 + i];
    const double u = x[kU0 + i];
    const double du = (rw * omega - vcx) - std::fabs(vcx) * u / sigma;
    double kappa = u / sigma + ch.slip_damping_s * du / sigma;
    kappa = std::clamp(kappa, -2.0, 2.0);

    TireCorner corner;
    corner.cornering_stiffness_n_per_rad =
        front ? v.cornering_stiffness_front_n_per_rad : v.cornering_stiffness_rear_n_per_rad;
    corner.longitudinal_stiffness_per_fz = v.longitudinal_stiffness;
    corner.nominal_load_n = front ? fz_f0 : fz_r0;
    const TireForces tf = tire_forces(v.tire, corner, fz[i], in.mu_road[i], kappa, tan_alpha);

    const double fbx = tf.fx_n * c - tf.fy_n * s;
    const double fby = tf.fx_n * s + tf.fy_n * c;
    sum_fx += fbx;
    sum_fy += fby;
    mz += px[i] * fby - py[i] * fbx;
    n_direct += px[i] * tf.fx_n * s - py[i] * tf.fx_n * c;

    const double m_roll = v.chassis.rolling_resistance * fz[i] * rw *
                          std::tanh(omega / ch.rolling_resistance_speed_radps);
    dx[kOmega0 + i] = (in.torque_nm[i] - rw * tf.fx_n - m_roll) / v.wheel_inertia_kgm2;
    dx[kU0 + i] = du;

    if (out != nullptr) {
      out->fz_n[i] = fz[i];
      out->fx_n[i] = tf.fx_n;
      out->fy_n[i] = tf.fy_n;
      out->slip_ratio[i] = kappa;
      out->slip_angle_rad[i] = std::atan(tan_alpha);
      out->peak_force_n[i] = tf.peak_force_n;
      out->peak_ratio[i] = peak_ratio(v.tire, tf);
      axle_force[front ? 0 : 1] += std::hypot(tf.fx_n, tf.fy_n);
      axle_peak[front ? 0 : 1] += tf.peak_force_n;
    }
  }

  const double drag = 0.5 * ch.air_density_kgpm3 * ch.drag_area_m2 * vx * std::fabs(vx);
  const double fx_spec = (sum_fx - drag) / m;
  const double fy_spec = sum_fy / m;
  const double ax = grav.gx == 0.0 ? fx_spec : fx_spec + grav.gx;
  const double ay = grav.gy == 0.0 ? fy_spec : fy_spec + grav.gy;
  dx[kVx] = ax + r * vy;
  dx[kVy] = ay - r * vx;
  dx[kR] = mz / v.yaw_inertia_kgm2;
  const double cp = std::cos(x[kPsi]);
  const double sp = std::sin(x[kPsi]);
  dx[kX] = vx * cp - vy * sp;
  dx[kY] = vx * sp + vy * cp;
  dx[kPsi] = r;
  dx[kDist] = std::hypot(vx, vy);
  const double tau = std::max(ch.load_transfer_time_constant_s, 1e-4);
  dx[kAxF] = (fx_spec - x[kAxF]) / tau;
  dx[kAyF] = (fy_spec - x[kAyF]) / tau;

  if (out != nullptr) {
    out->ax_mps2 = ax;
    out->ay_mps2 = ay;
    out->fx_spec_mps2 = fx_spec;
    out->fy_spec_mps2 = fy_spec;
    // Body roll from the lagged lateral specific force (the lag that stands for
    // the roll dynamics in the load transfer); the IMU is fixed to the body, so
    // its y axis tilts by phi towards the road normal and reads g_n sin(phi) of it.
    constexpr double kDegToRad = 0.017453292519943295;
    const double phi = ch.roll_gradient_deg_per_g * kDegToRad * x[kAyF] / kGravity;
    out->roll_rad = phi;
    out->imu_ax_mps2 = fx_spec;
    out->imu_ay_mps2 = phi == 0.0 ? fy_spec : fy_spec * std::cos(phi) + grav.gn * std::sin(phi);
    for (std::size_t a = 0; a < 2; ++a) {
      out->utilisation[a] = axle_peak[a] > 0.0 ? axle_force[a] / axle_peak[a] : 0.0;
    }
    out->yaw_moment_nm = mz;
    out->direct_yaw_moment_nm = n_direct;
    out->drag_n = drag;
  }
}

void rk4_step(const TruthVehicle& v, State& x, const Inputs& in, double dt_s) {
  State k1, k2, k3, k4, tmp;
  derivatives(v, x, in, k1, nullptr);
  for (std::size_t i = 0; i < kStateSize; ++i) tmp[i] = x[i] + 0.5 * dt_s * k1[i];
  derivatives(v, tmp, in, k2, nullptr);
  for (std::size_t i = 0; i < kStateSize; ++i) tmp[i] = x[i] + 0.5 * dt_s * k2[i];
  derivatives(v, tmp, in, k3, nullptr);
  for (std::size_t i = 0; i < kStateSize; ++i) tmp[i] = x[i] + dt_s * k3[i];
  derivatives(v, tmp, in, k4, nullptr);
  for (std::size_t i = 0; i < kStateSize; ++i) {
    x[i] += dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
}

State rolling_state(const TruthVehicle& v, double speed_mps) {
  State x{};
  x[kVx] = speed_mps;
  for (std::size_t i = 0; i < kWheels; ++i) x[kOmega0 + i] = speed_mps / v.wheel_radius_m;
  return x;
}

}  // namespace betamu::sim
