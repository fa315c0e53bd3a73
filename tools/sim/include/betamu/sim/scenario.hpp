// Scenario files (config/scenarios/*.toml, format in docs/simulator.md): the
// truth of one simulated run — tires, chassis, road friction, driver, sensors
// and deliberate faults — without recompiling.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "betamu/params.hpp"
#include "betamu/protocol/frame_table.hpp"
#include "betamu/sim/profile.hpp"
#include "betamu/sim/vehicle_model.hpp"

namespace betamu::sim {

/// The sensor frames: the frame table's input rows (betamu/protocol/frame_table.hpp).
using SensorFrame = protocol::RxMsg;
inline constexpr std::size_t kFrameCount = protocol::kRxMsgCount;

/// The sensor signals.
enum class Signal : std::uint8_t {
  YawRate = 0,
  LatAccel,
  LongAccel,
  SteeringAngle,
  SteeringRate,
  WheelSpeedFL,
  WheelSpeedFR,
  WheelSpeedRL,
  WheelSpeedRR,
  MotorCurrentFL,
  MotorCurrentFR,
  MotorCurrentRL,
  MotorCurrentRR,
  GroundSpeed,
  Count
};
inline constexpr std::size_t kSignalCount = static_cast<std::size_t>(Signal::Count);

/// The frame's name in scenario files: its DBC name in lower case ("wheel_speed_front").
const char* frame_name(SensorFrame f);
const char* signal_name(Signal s);
/// The frame that carries a signal.
SensorFrame frame_of(Signal s);

/// Noise, bias and resolution of one signal, in its SI unit.
struct SensorChannel {
  double noise_std = 0.0;   ///< white noise standard deviation
  double bias = 0.0;        ///< constant offset
  double resolution = 0.0;  ///< sensor's own quantisation step before the CAN encoding (0: none)
  double scale = 1.0;       ///< gain: the sensor reads scale * truth (+ bias + noise), 1
};

struct SensorConfig {
  std::array<SensorChannel, kSignalCount> channels{};
  double jitter_s = 0.0003;  ///< each frame's send time deviates uniformly by up to +- this, s
  /// Phase of each sender's 10 ms schedule in s; unset: drawn from the seed.
  std::array<std::optional<double>, kFrameCount> phase_s{};
  /// Latency of each sender, s: a frame sent at t carries the signals of t - latency
  /// (the frames keep their 10 ms schedule).
  std::array<double, kFrameCount> latency_s{};
  std::optional<bool> ground_speed;   ///< unset: the vehicle file's inputs.ground_speed
  std::optional<bool> wheel_speeds;   ///< unset: inputs.wheel_speeds
  std::optional<bool> motor_currents; ///< unset: inputs.motor_currents
};

/// Default sensor noise (docs/simulator.md, "Sensors").
SensorConfig default_sensor_config();

enum class FaultType { Dropout, BadCrc, BadDlc, StuckCounter, Bias, Invalid };

struct Fault {
  FaultType type = FaultType::Dropout;
  std::vector<SensorFrame> frames;  ///< frame faults (and Invalid of whole frames)
  std::vector<Signal> signals;      ///< Bias, Invalid of single signals
  double start_s = 0.0;
  double end_s = std::numeric_limits<double>::infinity();
  double value = 0.0;     ///< Bias: offset in the signal's SI unit
  std::uint32_t every = 1;  ///< BadCrc, BadDlc: every n-th frame inside the interval
  bool hold_counter = false;  ///< Dropout: the sender's counter stops while it is silent
};

struct RoadConfig {
  double mu = 1.0;                ///< base friction coefficient at nominal load
  bool distance_basis = false;    ///< steps and patches in m travelled (else s)
  double transition = 0.0;        ///< width of a linear blend at each step, s or m
  std::vector<std::pair<double, double>> steps;  ///< (from, mu): mu from here on
  std::vector<std::array<double, 3>> patches;    ///< (from, to, mu): mu inside [from, to)
  double bank_rad = 0.0;   ///< bank across the path, rad (+ = left side lower)
  double grade_rad = 0.0;  ///< grade along the path, rad (+ = uphill); the key is in %
  double mu_at(double where) const;
};

enum class DriveMode { Speed, Torque };

struct DriveConfig {
  DriveMode mode = DriveMode::Torque;
  Profile speed_mps;         ///< target speed (Speed mode), m/s
  Profile torque_all_nm;     ///< torque of each wheel (Torque mode), N m
  Profile torque_front_nm;   ///< added to each front wheel (Torque mode), N m
  Profile torque_rear_nm;    ///< added to each rear wheel (Torque mode), N m
  double front_share = 0.5;  ///< Speed mode: share of the drive torque on the front axle, 1
  double max_torque_nm = 800.0;  ///< limit of each motor, N m
  double kp_per_s = 2.0;         ///< speed controller: force = m (kp e + ki int e) + feedforward
  double ki_per_s2 = 0.5;
};

/// A vehicle-file key overridden for the truth only ("tire.cornering_stiffness_front").
struct TruthOverride {
  std::string key;
  double value = 0.0;
};

struct Scenario {
  std::string name;         ///< file name without .toml
  std::string path;
  std::string description;
  double duration_s = 10.0;
  double initial_speed_mps = 0.0;
  double initial_yaw_rate_radps = 0.0;
  double initial_lateral_speed_mps = 0.0;
  TireCoefficients tire;
  ChassisConfig chassis;
  std::vector<TruthOverride> truth_overrides;
  double cornering_stiffness_scale = 1.0;  ///< truth C = vehicle C * scale (both axles)
  double mass_scale = 1.0;            ///< truth m = vehicle m * scale (static loads follow)
  double yaw_inertia_scale = 1.0;     ///< truth I_z = vehicle I_z * scale
  double cg_to_front_axle_scale = 1.0;  ///< truth l_f = vehicle l_f * scale, l_r = L - l_f (L fixed)
  double steering_ratio_scale = 1.0;  ///< truth i_s = vehicle i_s * scale
  RoadConfig road;
  Profile steering_rad;          ///< steering-wheel angle, rad (or road-wheel, see below)
  bool steering_road_wheel = false;  ///< the profile is a road-wheel angle (times the ratio)
  DriveConfig drive;
  Profile yaw_moment_nm;         ///< direct yaw moment from left/right torque difference, N m
  SensorConfig sensors = default_sensor_config();
  std::vector<Fault> faults;
};

/// Loads a scenario file; SCENARIO may be a name (looked up in scenario_dir())
/// or a path. On failure returns false with error "FILE: KEY: reason".
bool load_scenario(const std::string& name_or_path, Scenario& out, std::string& error);

/// The shipped scenarios' directory: $BETAMU_SCENARIO_DIR, else betamu::config::data_dir()/scenarios
/// (an installation's share/betamu/scenarios, a build tree's link to config/scenarios).
std::string scenario_dir();

/// Names of the scenarios in scenario_dir(), sorted.
std::vector<std::string> list_scenarios();

/// The truth vehicle of a scenario: the vehicle file's values, the scenario's
/// overrides, chassis and tire coefficients. False with error on an unknown key.
bool make_truth(const Params& vehicle, const Scenario& sc, TruthVehicle& out, std::string& error);

}  // namespace betamu::sim
