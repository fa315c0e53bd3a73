// A test vehicle model for the core's tests, written independently of the
// observer's code: double precision, planar rigid body (v_x, v_y, r), four
// arctan tires with exact slip angles atan2(), friction ellipse, quasi-static
// load transfer from the body's own accelerations, front forces turned by
// delta, RK4 at 1 ms. Sensors are sampled from its states.
#pragma once

#include <cmath>
#include <cstdint>

#include "betamu/core/estimator.hpp"
#include "betamu/core/tire.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

namespace testveh {

/// The default vehicle's parameters with the tire law of this test vehicle
/// (arctan) and a physical mu_default whose arctan model value is the former
/// default 0.9: the observer's model and the truth then share one family.
inline betamu::Params params() {
  betamu::Params p = betamu::default_params();
  p.tire.law = betamu::TireLaw::Arctan;
  p.tire.mu_default = 0.9f / betamu::core::kArctanPeakRatio;
  return p;
}

struct Vehicle {
  // Parameters (truth): the vehicle file's (the constructor), the tire's
  // slip slope at tire.longitudinal_stiffness's default.
  double m = 0, iz = 0, lf = 0, lr = 0, tf = 0, tr = 0, h = 0;
  double cf = 0, cr = 0;  // one tire, N/rad
  double mu = 0.9;
  double rw = 0, kt = 0, kslip = 20.0;
  double load_exp = 1.0;   // C_i = C (F_z / F_z,static)^load_exp
  bool hold_speed = true;  // v_x follows `accel` by a virtual longitudinal force
  double accel = 0.0;      // dv_x/dt while hold_speed, m/s^2
  // States.
  double vx = 20, vy = 0, r = 0;
  // Inputs.
  double delta = 0;      // rad
  double fx[4] = {0, 0, 0, 0};  // drive force per wheel, N
  // Last accelerations (sensor values and load transfer).
  double ax = 0, ay = 0, rdot = 0;
  double fz[4] = {0, 0, 0, 0};

  static constexpr double g = 9.80665;

  explicit Vehicle(const betamu::Params& p, double mu_true = 0.9) {
    m = p.vehicle.mass_kg;
    iz = p.vehicle.yaw_inertia_kgm2;
    lf = p.vehicle.cg_to_front_axle_m;
    lr = p.vehicle.cg_to_rear_axle_m;
    tf = p.vehicle.track_front_m;
    tr = p.vehicle.track_rear_m;
    h = p.vehicle.cg_height_m;
    cf = p.tire.cornering_stiffness_front_n_per_rad;
    cr = p.tire.cornering_stiffness_rear_n_per_rad;
    rw = p.wheel.radius_m;
    kt = p.wheel.motor_torque_constant_nm_per_a;
    mu = mu_true;
    loads();
  }

  double beta() const { return std::atan2(vy, vx); }

  void loads() {
    const double L = lf + lr;
    const double f0 = 0.5 * m * g * lr / L, r0 = 0.5 * m * g * lf / L;
    const double dx = 0.5 * m * ax * h / L;
    const double dyf = m * lr / L * ay * h / tf, dyr = m * lf / L * ay * h / tr;
    fz[0] = std::fmax(f0 - dx - dyf, 10.0);
    fz[1] = std::fmax(f0 - dx + dyf, 10.0);
    fz[2] = std::fmax(r0 + dx - dyr, 10.0);
    fz[3] = std::fmax(r0 + dx + dyr, 10.0);
  }

  static double arctan_fy(double alpha, double c, double mu, double fz, double fxw) {
    const double u = std::fmin(std::fabs(fxw) / (mu * fz), 1.0);
    const double kx = std::sqrt(1.0 - u * u);
    return -kx * (2.0 / M_PI) * mu * fz * std::atan(M_PI * c * alpha / (2.0 * mu * fz));
  }

  // Derivatives of (vx, vy, r); also sets ax, ay (body accelerations).
  void deriv(double x_vx, double x_vy, double x_r, double& dvx, double& dvy, double& dr,
             double& oax, double& oay) const {
    const double af = std::atan2(x_vy + lf * x_r, x_vx) - delta;
    const double ar = std::atan2(x_vy - lr * x_r, x_vx);
    double fyt[4];
    const double L = lf + lr;
    const double fs[2] = {0.5 * m * g * lr / L, 0.5 * m * g * lf / L};
    for (int i = 0; i < 4; ++i) {
      const bool front = i < 2;
      const double c = (front ? cf : cr) * std::pow(fz[i] / fs[front ? 0 : 1], load_exp);
      fyt[i] = arctan_fy(front ? af : ar, c, mu, fz[i], fx[i]);
    }
    const double cd = std::cos(delta), sd = std::sin(delta);
    double fxb[4], fyb[4];
    for (int i = 0; i < 2; ++i) {
      fxb[i] = fx[i] * cd - fyt[i] * sd;
      fyb[i] = fx[i] * sd + fyt[i] * cd;
    }
    for (int i = 2; i < 4; ++i) {
      fxb[i] = fx[i];
      fyb[i] = fyt[i];
    }
    const double yy[4] = {tf / 2, -tf / 2, tr / 2, -tr / 2};
    const double xx[4] = {lf, lf, -lr, -lr};
    double sfx = 0, sfy = 0, mz = 0;
    for (int i = 0; i < 4; ++i) {
      sfx += fxb[i];
      sfy += fyb[i];
      mz += xx[i] * fyb[i] - yy[i] * fxb[i];
    }
    oay = sfy / m;
    oax = hold_speed ? 0.0 : sfx / m;
    dvx = hold_speed ? accel : sfx / m + x_vy * x_r;
    if (hold_speed) {
      oax = accel - x_vy * x_r;  // a_x = dv_x/dt - v_y r
    }
    dvy = sfy / m - x_vx * x_r;
    dr = mz / iz;
  }

  void step(double dt) {
    loads();
    double k[4][3];
    double s0[3] = {vx, vy, r};
    double tmp[3];
    const double w[4] = {0, 0.5, 0.5, 1.0};
    for (int j = 0; j < 4; ++j) {
      for (int q = 0; q < 3; ++q) tmp[q] = s0[q] + (j == 0 ? 0.0 : w[j] * dt * k[j - 1][q]);
      double a, b;
      deriv(tmp[0], tmp[1], tmp[2], k[j][0], k[j][1], k[j][2], a, b);
      if (j == 0) {
        rdot = k[j][2];
      }
    }
    for (int q = 0; q < 3; ++q) s0[q] += dt / 6.0 * (k[0][q] + 2 * k[1][q] + 2 * k[2][q] + k[3][q]);
    vx = s0[0];
    vy = s0[1];
    r = s0[2];
    double a, b, d0, d1, d2;
    deriv(vx, vy, r, d0, d1, d2, a, b);
    ax = a;
    ay = b;
  }

  // Steady-state: run with the current inputs for t seconds.
  void settle(double t, double dt = 0.001) {
    const int n = static_cast<int>(t / dt + 0.5);
    for (int i = 0; i < n; ++i) step(dt);
  }

  double wheel_ground_speed(int i) const {
    const double yy[4] = {tf / 2, -tf / 2, tr / 2, -tr / 2};
    const double vxw = vx - r * yy[i];
    if (i >= 2) return vxw;
    const double vyw = vy + r * lf;
    return vxw * std::cos(delta) + vyw * std::sin(delta);
  }

  // Sensor sample at time t_us (no noise), optional slip per wheel.
  betamu::core::EstimatorInputs sample(std::uint64_t t_us, const double slip[4] = nullptr,
                                       bool ground = false) const {
    betamu::core::EstimatorInputs in;
    in.time_us = t_us;
    in.yaw_rate_radps = static_cast<float>(r);
    in.yaw_rate_valid = true;
    in.lat_accel_mps2 = static_cast<float>(ay);
    in.lat_accel_valid = true;
    in.long_accel_mps2 = static_cast<float>(ax);
    in.long_accel_valid = true;
    in.road_wheel_angle_rad = static_cast<float>(delta);
    in.steering_valid = true;
    for (int i = 0; i < 4; ++i) {
      const double s = slip ? slip[i] : 0.0;
      in.wheel_speed_radps[i] = static_cast<float>(wheel_ground_speed(i) * (1.0 + s) / rw);
      in.wheel_speed_valid[i] = true;
      in.motor_current_a[i] = static_cast<float>(fx[i] * rw / kt);
      in.motor_current_valid[i] = true;
    }
    in.ground_speed_mps = static_cast<float>(vx);
    in.ground_speed_valid = ground;
    return in;
  }
};

/// Steering angle (rad) that holds the vehicle in a steady corner at
/// ay_target (m/s^2) at speed v (m/s): an integral "driver" over 20 s.
inline double steady_corner_delta(const betamu::Params& p, double mu, double v, double ay_target,
                                  double cs_scale = 1.0) {
  Vehicle car(p, mu);
  car.cf *= cs_scale;
  car.cr *= cs_scale;
  car.vx = v;
  for (int i = 0; i < 20000; ++i) {
    car.delta += 0.02 * (ay_target - car.ay) * 0.001;
    car.step(0.001);
  }
  return car.delta;
}

/// Runs the estimator against the vehicle for n periods of 10 ms (the
/// vehicle at 1 ms), calling f(k, car, out) after each period.
template <class F>
void drive(Vehicle& car, betamu::core::Estimator& est, std::uint64_t& t_us, int n, F f) {
  betamu::core::EstimatorOutputs out;
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < 10; ++j) car.step(0.001);
    t_us += 10000;
    const betamu::core::EstimatorInputs in = car.sample(t_us);
    est.step(in, out);
    f(k, car, out);
  }
}

constexpr double kDeg = 180.0 / M_PI;

}  // namespace testveh
