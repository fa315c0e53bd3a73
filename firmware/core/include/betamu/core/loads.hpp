// Per-tire vertical loads with quasi-static load transfer from the measured
// accelerations (flat road, rigid body, lateral transfer split between the
// axles in proportion to their static loads). Wheel order FL, FR, RL, RR.
#pragma once

#include "betamu/params.hpp"

namespace betamu::core {

/// Static load of one front / rear tire, N.
float static_load_front_n(const Params& p);
float static_load_rear_n(const Params& p);

/// Loads from long./lat. acceleration (m/s^2, ISO 8855: a_y > 0 in a left
/// turn loads the right wheels). Non-finite accelerations count as 0; each
/// acceleration is bounded to +-3 g and each load to >= 2 % of its static
/// load (a lifted wheel keeps a small positive load for the tire model).
void wheel_loads(const Params& p, float ax_mps2, float ay_mps2, float fz_n[4]);

/// Cornering stiffness of tire i at load fz_n: the configured C (one tire at
/// its static load) times (F_z / F_z,static)^observer.cornering_load_exponent,
/// N/rad. c_scale: the identified scale on both configured C
/// (cornering_adaptation.hpp), 1.
float tire_stiffness_at_load(const Params& p, int i, float fz_n, float c_scale = 1.0f);

}  // namespace betamu::core
