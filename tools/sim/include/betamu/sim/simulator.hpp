// The simulation run: driver, road, vehicle, sensors with their send schedules
// and faults; produces the sensor messages (to be packed into CAN frames) and
// the truth rows (docs/simulator.md).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "betamu/params.hpp"
#include "betamu/sim/scenario.hpp"
#include "betamu/sim/vehicle_model.hpp"

namespace betamu::sim {

/// Log and truth clock: seconds since the Unix epoch at simulation time 0.
inline constexpr std::uint64_t kEpochUs = 1700000000ull * 1000000ull;

enum class Corruption : std::uint8_t { None = 0, BadCrc, BadDlc };

/// One transmission of one sensor frame, in physical units.
struct SensorMessage {
  std::uint64_t time_us = 0;  ///< send time, us since simulation start
  SensorFrame frame = SensorFrame::Imu;
  std::uint8_t counter = 0;   ///< alive counter, 0..15
  std::array<double, 3> values{};  ///< signals in the frame's order (frame_signals)
  std::array<bool, 3> valid{};
  Corruption corruption = Corruption::None;
  bool stuck_counter = false;  ///< counter repeated on purpose
};

/// The signals of a frame, in their order in SensorMessage::values; returns the count.
std::size_t frame_signals(SensorFrame f, std::array<Signal, 3>& out);

/// One row of the truth CSV (SI units, angles in rad).
struct TruthRow {
  std::uint64_t t_us = 0;        ///< simulation time, us (CSV: epoch + t, s)
  double beta = 0.0;             ///< atan2(v_y, v_x) at the CG, rad
  double mu = 0.0;               ///< road friction at the CG, at nominal load
  double vx = 0.0;               ///< m/s
  double vy = 0.0;               ///< m/s
  double yaw_rate = 0.0;         ///< rad/s
  double lat_accel = 0.0;        ///< a_y = dv_y/dt + v_x r, m/s^2
  double long_accel = 0.0;       ///< a_x = dv_x/dt - v_y r, m/s^2
  double steering_wheel_angle = 0.0;  ///< rad
  double steering_wheel_rate = 0.0;   ///< rad/s
  double road_wheel_angle = 0.0;      ///< rad
  double alpha_f = 0.0;          ///< front axle slip angle (mean of its tires), rad
  double alpha_r = 0.0;          ///< rear axle slip angle, rad
  double fy_f = 0.0;             ///< front axle lateral force (wheel frames), N
  double fy_r = 0.0;             ///< rear axle lateral force, N
  double fx_f = 0.0;             ///< front axle longitudinal force (wheel frames), N
  double fx_r = 0.0;             ///< rear axle longitudinal force, N
  double n_yaw = 0.0;            ///< N: yaw moment of the longitudinal tire forces, N m
  std::array<double, kWheels> slip{};    ///< slip ratios FL, FR, RL, RR, 1
  std::array<double, kWheels> fz{};      ///< vertical loads, N
  std::array<double, kWheels> omega{};   ///< wheel speeds, rad/s
  std::array<double, kWheels> torque{};  ///< wheel torques, N m
  std::array<double, kWheels> fx{};      ///< tire longitudinal forces, N
  std::array<double, kWheels> fy{};      ///< tire lateral forces, N
  std::array<double, kWheels> mu_wheel{};  ///< road friction each wheel sees
  double x = 0.0;                ///< position, m
  double y = 0.0;                ///< position, m
  double psi = 0.0;              ///< heading, rad
  double distance = 0.0;         ///< distance travelled, m
  // Appended columns (after `distance` in the CSV):
  double u = 0.0;                ///< utilisation: max(u_f, u_r), 1
  double u_f = 0.0;              ///< front axle: (|F_FL| + |F_FR|) / (mu(F_z,FL) F_z,FL + mu(F_z,FR) F_z,FR), 1
  double u_r = 0.0;              ///< rear axle, likewise, 1
  std::array<double, kWheels> peak_ratio{};  ///< normalised slip over its peak value (>= 1: past the peak), 1
  double roll = 0.0;             ///< body roll angle (+ = right side down), rad
  double imu_lat_accel = 0.0;    ///< ideal body-fixed IMU a_y (specific force, roll tilt), m/s^2
  double imu_long_accel = 0.0;   ///< ideal body-fixed IMU a_x (specific force), m/s^2
};

/// The largest level U that the truth's utilisation u stays at or above for at
/// least window_s without a break (0 when it never does): a run "reaches x %"
/// when this is >= x / 100 with window_s = 0.2 s.
double sustained_utilisation(const std::vector<TruthRow>& truth, double window_s);

/// An axle's peak ratio: the mean of its two wheels' peak_ratio (>= 1: the axle's
/// slip past the slip of its force peak); a row's is the larger axle's, 1.
double axle_peak_ratio(const TruthRow& row);

/// The largest level P that axle_peak_ratio stays at or above for at least
/// window_s without a break (0 when it never does): a run "passes its peak by
/// x %" when this is >= 1 + x / 100.
double sustained_peak_ratio(const std::vector<TruthRow>& truth, double window_s);

struct SimOptions {
  std::uint64_t seed = 1;
  std::uint64_t step_us = 1000;     ///< integration step, us
  std::uint32_t truth_every = 1;    ///< a truth row every n steps
  double duration_s = -1.0;         ///< < 0: the scenario's duration
};

struct SimResult {
  TruthVehicle vehicle;                 ///< the truth vehicle the run used
  std::vector<SensorMessage> messages;  ///< sorted by time, then frame
  std::vector<TruthRow> truth;
  /// Per frame: transmissions a receiver must reject because of an injected
  /// fault: bad CRC, bad DLC, a repeated counter (stuck sender, or the first
  /// frame after a dropout of a multiple of 16 frames whose counter ran on).
  std::array<std::uint32_t, kFrameCount> rejected_on_purpose{};
  /// The same by the reason a receiver gives (its checks' order: DLC, then
  /// CRC, then the counter): rejected_on_purpose = dlc + crc + counter.
  std::array<std::uint32_t, kFrameCount> rejected_dlc{};
  std::array<std::uint32_t, kFrameCount> rejected_crc{};
  std::array<std::uint32_t, kFrameCount> rejected_counter{};
  /// Per frame: transmissions (after dropouts).
  std::array<std::uint32_t, kFrameCount> transmitted{};
  /// Per frame: transmissions suppressed by dropouts.
  std::array<std::uint32_t, kFrameCount> dropped{};
  /// Per frame: whether the vehicle sends it.
  std::array<bool, kFrameCount> sent{};
};

/// Multiplies a scenario's excitation by k: the steering profile when it has
/// one, else the drive's torque profiles (a traction phase). False with error
/// when it has neither.
bool scale_excitation(Scenario& sc, double k, std::string& error);

/// What reach_utilisation levels: the sustained utilisation u, or the sustained
/// axle peak ratio (a run past its force peak: u cannot exceed 1 there).
enum class ReachMeasure { Utilisation, PeakRatio };

struct ReachResult {
  double scale = 1.0;      ///< factor applied to the excitation
  double achieved = 0.0;   ///< the sustained measure of the run with it (window_s)
  int runs = 0;            ///< simulations it took
};

/// Finds the factor k on the scenario's excitation (scale_excitation) with
/// which its truth's utilisation, sustained for window_s, is within tolerance
/// of target: steps by factors of 1.25 from k = 1 until the target is bracketed,
/// then bisects geometrically (at most 40 more runs). sc is left scaled by the
/// factor found. False with error when no factor up to 1.25^32 reaches the target.
/// measure PeakRatio levels sustained_peak_ratio instead of the utilisation.
bool reach_utilisation(Scenario& sc, const Params& vehicle, const SimOptions& opt, double target,
                       double tolerance, double window_s, ReachResult& out, std::string& error,
                       ReachMeasure measure = ReachMeasure::Utilisation);

/// Runs a scenario on a vehicle. False with error on an inconsistent setup.
bool simulate(const Scenario& sc, const Params& vehicle, const SimOptions& opt, SimResult& out,
              std::string& error);

}  // namespace betamu::sim
