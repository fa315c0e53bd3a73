#include "betamu/core/loads.hpp"

#include <cmath>

#include "betamu/core/math.hpp"

namespace betamu::core {

float static_load_front_n(const Params& p) {
  const float wb = p.vehicle.cg_to_front_axle_m + p.vehicle.cg_to_rear_axle_m;
  return 0.5f * p.vehicle.mass_kg * kGravity_mps2 * p.vehicle.cg_to_rear_axle_m / wb;
}

float static_load_rear_n(const Params& p) {
  const float wb = p.vehicle.cg_to_front_axle_m + p.vehicle.cg_to_rear_axle_m;
  return 0.5f * p.vehicle.mass_kg * kGravity_mps2 * p.vehicle.cg_to_front_axle_m / wb;
}

void wheel_loads(const Params& p, float ax_mps2, float ay_mps2, float fz_n[4]) {
  const float lim = 3.0f * kGravity_mps2;
  const float ax = finite(ax_mps2) ? clampf(ax_mps2, -lim, lim) : 0.0f;
  const float ay = finite(ay_mps2) ? clampf(ay_mps2, -lim, lim) : 0.0f;
  const float m = p.vehicle.mass_kg;
  const float h = p.vehicle.cg_height_m;
  const float lf = p.vehicle.cg_to_front_axle_m;
  const float lr = p.vehicle.cg_to_rear_axle_m;
  const float wb = lf + lr;
  const float f0 = static_load_front_n(p);
  const float r0 = static_load_rear_n(p);
  // Longitudinal transfer: m a_x h / L off the front axle, onto the rear.
  const float dx = 0.5f * m * ax * h / wb;
  // Lateral transfer per axle: m_axle a_y h / track, onto the right wheels
  // when a_y > 0 (left turn).
  const float dyf = (m * lr / wb) * ay * h / p.vehicle.track_front_m;
  const float dyr = (m * lf / wb) * ay * h / p.vehicle.track_rear_m;
  fz_n[0] = maxf(f0 - dx - dyf, 0.02f * f0);
  fz_n[1] = maxf(f0 - dx + dyf, 0.02f * f0);
  fz_n[2] = maxf(r0 + dx - dyr, 0.02f * r0);
  fz_n[3] = maxf(r0 + dx + dyr, 0.02f * r0);
}

float tire_stiffness_at_load(const Params& p, int i, float fz_n, float c_scale) {
  const bool front = i < 2;
  const float c = c_scale * (front ? p.tire.cornering_stiffness_front_n_per_rad
                                   : p.tire.cornering_stiffness_rear_n_per_rad);
  const float e = p.observer.cornering_load_exponent;
  if (e <= 0.0f) {
    return c;
  }
  const float f0 = front ? static_load_front_n(p) : static_load_rear_n(p);
  const float ratio = clampf(finite(fz_n) ? fz_n / f0 : 1.0f, 0.02f, 3.0f);
  return e >= 1.0f ? c * ratio : c * std::pow(ratio, e);
}

}  // namespace betamu::core
