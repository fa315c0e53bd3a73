// Online identification of the cornering stiffness (beyond the paper): one
// scale factor s on both axles' configured C, from quasi-steady corners in the
// tires' near-linear range.
//
// The kinematics give the slip-angle difference the vehicle has,
//   alpha_f - alpha_r = L gamma / v - delta              (known, "dalpha"),
// and the measured axle lateral forces (m a_y and I_z gamma_dot - N split over
// the axles) give, through the observer's own tire model with C scaled by s,
//   alpha_f - alpha_r = X / s,   X = the model's slip-angle difference at s = 1
// (for the arctan model the slip angle for a given force scales exactly with
// 1/C). So X = s dalpha: a scalar least-squares problem in s, solved
// recursively with forgetting. Below the peak every tire model's slip angle
// for a given force scales with 1/C, which is why a wrong C is the one error
// the nonlinear observer cannot otherwise absorb (paper Fig. 6).
//
// Updates only while the data inform s and the linear-range assumption holds:
// the observer running, |a_y| between kMinAy and kMaxUtilisation mu g, the yaw acceleration and the driving
// forces small, |dalpha| above a floor. Acts only while the data determine s:
// the fit's standard error from its residual is small and, where corners at
// both halves of the window's |a_y| were seen, their fits agree (a scale is
// the same at every utilisation; an offset or a slip law the model does not
// have is not). docs/observer.md, "Cornering stiffness: one identified scale".
// No heap, single precision.
#pragma once

#include "betamu/core/mu_estimator.hpp"
#include "betamu/params.hpp"

namespace betamu::core {

class CorneringAdaptation {
 public:
  /// p is referenced, not copied: it must outlive this object (the
  /// estimator's one parameter set; a temporary is refused).
  void init(const Params& p, float dt_s);
  void init(const Params&& p, float dt_s) = delete;
  void reset();
  /// One period on the lateral mu solution's (low-passed) inputs, with the
  /// mu in use; returns true when s was updated. in.valid: the observer runs
  /// on valid inputs (the other LateralMuInput fields are not used).
  bool step(const LateralMuInput& in, float mu_in_use);
  /// The scale on the configured cornering stiffnesses, 1 (1 until informed).
  float scale() const { return scale_; }
  /// Accumulated information sum(w dalpha^2), rad^2 (forgetting applied).
  float information() const { return info_[0] + info_[1]; }
  /// The least-squares s of X = s dalpha, 1 until informed.
  float fit() const { return fit_; }
  /// Its relative standard error sigma(s) / s, 1 (0 until informed).
  float relative_error() const { return sigma_ln_; }
  /// |ln(s_upper / s_lower)| of the two bands' fits, 1 (0 until both are informed).
  float band_disagreement() const { return band_ln_; }
  /// How far the data determine s: 1 (s = fit) to 0 (s = 1), 1.
  float consistency() const { return consistency_; }
  /// How far the bands agree with the model's structure: 1 (their fits agree)
  /// to 0 (they disagree by the band test above: the vehicle's slip
  /// difference does not grow with the force as the model's does at any one
  /// stiffness scale); 1 until both bands are informed (nothing contradicts
  /// the model yet), then the last test's value.
  float structure_consistency() const { return structure_; }

 private:
  /// The pooled fit, its standard error and the bands' agreement from the
  /// sums (fit_, sigma_ln_, band_ln_, structure_, consistency_).
  void update_fit();
  const Params* p_ = nullptr;  ///< the parameters given to init (not owned, never written)
  float forget_ = 1.0f;
  float samples_per_independent_ = 1.0f;  ///< correlation of consecutive samples, 1
  // Per band (lower, upper half of the window's |a_y|), forgetting applied:
  float wsum_[2] = {0.0f, 0.0f};  ///< sum of the weights, 1
  float sxy_[2] = {0.0f, 0.0f};   ///< sum of w X dalpha, rad^2
  float info_[2] = {0.0f, 0.0f};  ///< sum of w dalpha^2, rad^2
  float sxx_[2] = {0.0f, 0.0f};   ///< sum of w X^2, rad^2 (for the residual)
  float sigma_ln_ = 0.0f;  ///< relative standard error of the pooled fit, 1
  float band_ln_ = 0.0f;   ///< |ln(s_hi / s_lo)|, 1
  float fit_ = 1.0f;
  float consistency_ = 0.0f;
  float structure_ = 1.0f;
  float scale_ = 1.0f;
};

}  // namespace betamu::core
