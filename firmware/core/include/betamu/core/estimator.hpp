// The estimation core's top-level interface: physical inputs with their
// validity in, beta and mu with their flags out. No I/O, no heap,
// single-precision float, fixed-size Eigen inside. The control task
// (firmware/task) feeds it from CAN; tests feed it directly.
//
// Wheel order everywhere: 0 FL, 1 FR, 2 RL, 3 RR. Signs: ISO 8855.
// The equations, singularities and rules are in docs/observer.md.
#pragma once

#include <cstdint>

#include "betamu/core/cornering_adaptation.hpp"
#include "betamu/core/drive_force.hpp"
#include "betamu/core/mu_estimator.hpp"
#include "betamu/core/observer.hpp"
#include "betamu/core/offsets.hpp"
#include "betamu/core/plausibility.hpp"
#include "betamu/core/signals.hpp"
#include "betamu/core/speed.hpp"
#include "betamu/core/status.hpp"
#include "betamu/params.hpp"

namespace betamu::core {

inline constexpr int kFL = 0;
inline constexpr int kFR = 1;
inline constexpr int kRL = 2;
inline constexpr int kRR = 3;

/// The estimator's diagnostics, declared once: the fields at the end of
/// EstimatorOutputs (in this order), the columns of the change indicator
/// (tools/change_indication) and the diagnostic columns of the replay CSV
/// (docs/control-task.md, "--csv"). Each entry is one of
///   F(field, initial value, description)  a float the CAN matrix does not carry,
///   P(field, initial value, description)  a float that a published frame also
///                                         carries (the replay CSV has its own column),
///   B(field, description)                 a flag,
///   K(field, description)                 a 2x2 float matrix.
#define BETAMU_ESTIMATOR_DIAGNOSTICS(F, P, B, K)                                                   \
  F(beta_kinematic_rad, 0.0f, "pure integration of a_y/v - gamma (offsets removed), rad")        \
  F(cp_front_n_per_rad, 0.0f, "front axle extended cornering power (arctan), N/rad")             \
  F(cp_rear_n_per_rad, 0.0f, "rear axle extended cornering power (arctan), N/rad")               \
  K(gain_k, "the observer gain K of the last sub-step")                                           \
  F(gain_coupling, 0.0f, "c of the paper gain (K(1,1) = c - 1)")                                 \
  F(ay_residual_mps2, 0.0f, "observer a_y_hat - measured a_y, m/s^2")                            \
  F(mu_longitudinal, 0.0f, "the longitudinal (RLS) estimate, 1")                                 \
  P(mu_lower_bound, 0.0f, "MuLowerBound: demonstrated friction, 1 (FRICTION_DETAIL)")            \
  F(yaw_rate_offset_radps, 0.0f, "estimated gyro offset, rad/s")                                 \
  F(lat_accel_offset_mps2, 0.0f, "estimated lateral accelerometer offset, m/s^2")                \
  F(long_accel_offset_mps2, 0.0f, "estimated longitudinal accelerometer offset, m/s^2")          \
  B(mu_longitudinal_active, "the longitudinal identification updated this period")              \
  B(mu_lateral_active, "the lateral adaptation acted this period")                               \
  B(wheels_slipping, "speed follows integrated LongAccel (all wheels slip)")                     \
  F(mu_lateral, 0.0f, "the lateral (axle-force) mu solution, 1")                                 \
  F(mu_lateral_sigma, 0.0f, "its standard deviation, 1")                                         \
  P(cornering_scale, 1.0f, "identified scale on the configured cornering stiffnesses, 1 (FRICTION_DETAIL CorneringScale)")

/// One control period's outputs. Every float is finite, always.
struct EstimatorOutputs {
  float beta_rad = 0.0f;              ///< body slip angle estimate, rad
  float yaw_rate_est_radps = 0.0f;    ///< observer's yaw rate, rad/s
  float alpha_front_rad = 0.0f;       ///< front axle slip angle, rad
  float alpha_rear_rad = 0.0f;        ///< rear axle slip angle, rad
  float mu = 0.0f;                    ///< RoadFriction: the road's physical peak |F|/F_z, 1
  float mu_model = 0.0f;              ///< the observer tire law's own mu parameter (equal to mu
                                      ///< for a law that peaks at mu F_z), 1
  float mu_uncertainty = 2.0f;        ///< MuUncertainty: one standard deviation of mu's error, 1
  float mu_confidence = 0.0f;         ///< 0..1
  float speed_mps = 0.0f;             ///< longitudinal speed used, m/s (negative reversing)
  float yaw_moment_nm = 0.0f;         ///< direct yaw moment N from the wheel forces, N m
  float fx_n[4] = {};                 ///< driving force per wheel, N
  float fz_n[4] = {};                 ///< vertical load per wheel, N
  EstimatorStatus status{};           ///< BetaValid, MuIdentified, ... as one word (status.hpp)
  std::uint16_t excluded_inputs = 0;  ///< inputs excluded as implausible (ExcludedInput bits;
                                      ///< FaultCodes 10..15, docs/plausibility.md)
  // Diagnostics (added by the core), declared once below.
#define BETAMU_DIAG_DECLARE_FLOAT(field, init, doc) float field = init;
#define BETAMU_DIAG_DECLARE_BOOL(field, doc) bool field = false;
#define BETAMU_DIAG_DECLARE_MATRIX(field, doc) float field[2][2] = {};
  BETAMU_ESTIMATOR_DIAGNOSTICS(BETAMU_DIAG_DECLARE_FLOAT, BETAMU_DIAG_DECLARE_FLOAT,
                               BETAMU_DIAG_DECLARE_BOOL, BETAMU_DIAG_DECLARE_MATRIX)
#undef BETAMU_DIAG_DECLARE_FLOAT
#undef BETAMU_DIAG_DECLARE_BOOL
#undef BETAMU_DIAG_DECLARE_MATRIX
};

/// The one output guard, the last act of Estimator::step: every float of o
/// finite (a non-finite one replaced by a safe value: beta and the slip
/// angles 0, mu and mu_model mu_default, ...; BetaValid then 0), and
/// FRICTION_DETAIL's values finite and inside their unsigned range
/// (MuLowerBound 0 with LowerBoundValid 0, MuUncertainty 2.0, CorneringScale
/// 1.0: "nothing known"). Returns true when a value was replaced (it then
/// raises numeric_guard, FaultCode 6). No other code guards the outputs.
bool guard_outputs(EstimatorOutputs& o, float mu_default);

/// The estimation core: offsets, loads, driving forces, speed, mu and the
/// beta observer (nonlinear or linear by observer.model).
class Estimator {
 public:
  Estimator() = default;
  /// Not copyable: the stages refer to this object's parameters.
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;
  /// (Re)initialises from parameters; no heap use after this (nor during).
  void init(const Params& p);
  /// Re-initialises the states, keeps the parameters.
  void reset();
  /// One control period (observer.period_ms).
  void step(const EstimatorInputs& in, EstimatorOutputs& out);

  const Params& params() const { return params_; }
  const Observer& observer() const { return observer_; }
  /// Test hook: sets the observer's state (rad, rad/s) as if it had run.
  void set_observer_state(float beta_rad, float yaw_rate_radps);

 private:
  // The stages of step(), in their order (docs/observer.md, "One step").
  /// Plausibility: validated with the implausible inputs excluded and every value not ok zeroed.
  Signals exclude_implausible(const Signals& validated);
  /// Sensor offsets: updates them and removes them from gamma, a_y, a_x.
  void remove_offsets(const Signals& s, StageValues& d);
  /// Vertical loads, driving forces and the direct yaw moment.
  void loads_and_forces(const Signals& s, StageValues& d);
  /// The vehicle speed and whether beta is observable.
  void estimate_speed(const Signals& s, StageValues& d);
  /// mu evidence from the wheels: one slip sample per wheel (valid or not).
  void longitudinal_evidence(const Signals& s, const StageValues& d, MuSample samples[4]) const;
  /// The lateral mu solution's inputs through their low-pass (lat_filter_).
  void filter_lateral_inputs(const Signals& s, const StageValues& d);
  /// mu evidence from the axle forces: the lateral solution on the filtered inputs.
  LateralMuResult lateral_evidence();
  /// The beta observer; returns whether it had to clamp its state.
  bool run_observer(const Signals& s, const StageValues& d, EstimatorOutputs& out);
  /// Every output finite and bounded (the one output guard), flags and diagnostics.
  void publish(const Signals& s, const StageValues& d, const LateralMuResult& lat, bool state_clamped,
               EstimatorOutputs& out);
  /// The diagnostics (not on the CAN matrix), each finite and bounded; guard
  /// is set if one had to be clamped.
  void publish_diagnostics(const LateralMuResult& lat, EstimatorOutputs& out, bool& guard) const;

  /// The quasi-steady beta the measurements imply (observer start), rad.
  float start_beta(float gamma_radps, float ay_mps2, float v_mps, const float fz_n[4],
                   const float fx_n[4]) const;

  /// The one parameter set: every stage below reads it (a pointer bound by
  /// init) or copied what it needs at init; nothing writes it. What is
  /// learned (the cornering-stiffness scale, mu) is state, passed to the
  /// stages that use it.
  Params params_{};
  float dt_s_ = 0.01f;
  Plausibility plaus_;
  OffsetEstimator offsets_;
  DriveForceObserver drive_;
  SpeedEstimator speed_;
  MuEstimator mu_;
  Observer observer_;
  CorneringAdaptation cornering_;
  ObserverModelMu model_mu_;  ///< the observer's model mu below the peak
  bool running_ = false;
  bool beta_guard_active_ = false;  ///< the last step's numeric guard was on beta's path
  float beta_hold_rad_ = 0.0f;
  float beta_kin_rad_ = 0.0f;
  float yaw_prev_radps_ = 0.0f;
  bool yaw_prev_ok_ = false;
  LateralMuResult lat_prev_{};  ///< warm start of the lateral mu solution
  /// The lateral mu solution's inputs, each through the same first-order
  /// low-pass at observer.mu_lateral_filter_hz (equal delay for all of them).
  /// Per period the raw measured axle forces carry the accelerometer's noise
  /// and the differentiated gyro's; and a frame that falls into the next
  /// period makes the yaw acceleration 0 and then twice its value. Unfiltered,
  /// the solution jumped by +-0.5 from period to period, and the asymmetric
  /// raise/lower rules turned that noise into a mu biased high and dependent
  /// on the tick phase (docs/observer.md, "Tick phase").
  LateralMuInput lat_filter_{};  ///< its state (valid: primed; alpha_rear_rad, mu: unused)
  float lat_filter_a_ = 1.0f;  ///< coefficient of that low-pass per period, 1
};

}  // namespace betamu::core
