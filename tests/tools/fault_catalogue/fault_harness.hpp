// The fault catalogue's harness (docs/plausibility.md, "Fault catalogue"):
// the frames of a shipped scenario from betamu-sim's library, fault
// injectors that transform the frame stream, the firmware's control task run
// in process on it, and the comparison with the fault-free run of the same
// scenario. Host code.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "betamu/hal/can_frame.hpp"
#include "betamu/params.hpp"
#include "betamu/protocol/can_matrix.hpp"

namespace fault {

using Frames = std::vector<betamu::hal::TimedCanFrame>;

/// One tick's published result.
struct TickRow {
  std::uint64_t t_us = 0;
  float beta_rad = 0.0f;
  float speed_mps = 0.0f;
  bool beta_valid = false;
  bool degraded = false;
  std::uint8_t code = 0;
  std::uint16_t active = 0;    ///< active_codes
  std::uint16_t excluded = 0;  ///< the estimator's excluded inputs
  float mu_model = 0.0f;       ///< the observer tire law's mu in use (EstimatorOutputs::mu_model)
};

/// A base scenario: the vehicle, its frames and their fault-free run.
struct Base {
  betamu::Params p;
  Frames frames;
  std::vector<TickRow> ref;
};

/// Simulates scenario `name` (seed 1) on the default vehicle; ground_speed:
/// the vehicle expects GROUND_SPEED (inputs.ground_speed) and the simulator
/// sends it.
bool make_base(const std::string& name, bool ground_speed, Base& out, std::string& error);

/// A jump of the task's clock: from tick index `at` on, every tick time and
/// the receive time of every frame that arrives from then on are shifted by
/// `shift_us`.
struct TimeJump {
  std::size_t at = 0;
  std::int64_t shift_us = 0;
};

/// Runs the control task on frames: ticks every period from the first frame
/// (as betamu-replay does), frames handed over up to each tick's time.
std::vector<TickRow> run(const betamu::Params& p, const Frames& frames, const TimeJump* jump = nullptr);

// --- Injectors (times in s of the frames' clock) ---------------------------
using ImuFn = std::function<void(betamu::protocol::ImuSignals&, double t_s)>;
using SteerFn = std::function<void(betamu::protocol::SteeringSignals&, double t_s)>;
using WheelFn = std::function<void(betamu::protocol::WheelSpeedSignals&, double t_s)>;
using GroundFn = std::function<void(betamu::protocol::GroundSpeedSignals&, double t_s)>;
/// The signals of the frames in [t0, t1) changed by fn, counter kept, CRC
/// recomputed (a sender that lies with a healthy frame).
void modify_imu(Frames& f, double t0, double t1, const ImuFn& fn);
void modify_steering(Frames& f, double t0, double t1, const SteerFn& fn);
void modify_wheels(Frames& f, std::uint32_t id, double t0, double t1, const WheelFn& fn);
void modify_ground(Frames& f, double t0, double t1, const GroundFn& fn);
/// Frames of `id` in [t0, t1) replaced by the last one before t0, bytes and
/// counter included (a frozen sender).
void freeze(Frames& f, std::uint32_t id, double t0, double t1);
/// Frames of `id` in [t0, t1) removed.
void drop(Frames& f, std::uint32_t id, double t0, double t1);
/// A sender reboot at t0: its counter restarts at 1 and counts on; the
/// frames of [t0, t0 + zero_s) carry the value 0 (Valid bits kept).
void reboot(Frames& f, std::uint32_t id, double t0, double zero_s);
/// Every frame of `id` in [t0, t1) sent twice (duplicates: the copy repeats
/// the counter) or swapped with its successor of the same id (reordering).
void duplicate(Frames& f, std::uint32_t id, double t0, double t1);
void reorder(Frames& f, std::uint32_t id, double t0, double t1);
/// Frames of `id` in [t0, t1) with a wrong CRC, a DLC of 7, or the counter
/// of the frame before (stuck counter).
void bad_crc(Frames& f, std::uint32_t id, double t0, double t1);
void bad_dlc(Frames& f, std::uint32_t id, double t0, double t1);
void stuck_counter(Frames& f, std::uint32_t id, double t0, double t1);
/// n random frames (fixed seed) of the input identifiers with a correct CRC
/// and random payload in [t0, t1) (a flood that passes the frame checks).
void flood(Frames& f, double t0, double t1, unsigned n, std::uint32_t seed);

/// The comparison of a faulted run with the fault-free one.
struct Score {
  int silent_bad_ticks = 0;  ///< BetaValid 1, Degraded 0, FaultCode 0 while beta > 1 deg or the
                             ///< speed > 10 % + 0.5 m/s off the fault-free run
  int silent_after_ticks = 0;  ///< those of silent_bad_ticks 20 ms or more after t1 (the estimator
                               ///< has seen the last faulty sample: every input is right again)
  int valid_bad2_ticks = 0;  ///< BetaValid 1 while beta > 2 deg off
  double max_beta_err_valid_deg = 0.0;  ///< largest |beta - beta_ref| while BetaValid 1, deg
  double detect_s = -1.0;    ///< first tick at or after t0 with Degraded, a FaultCode or BetaValid
                             ///< 0 where the fault-free run has 1, minus t0 (-1: never)
  std::uint16_t codes = 0;   ///< every active code in [t0, t1 + 1 s]
  std::uint16_t excluded = 0;  ///< every excluded input in [t0, t1 + 1 s]
  float mu_after = 0.0f;      ///< mu_model 0.1 s after t1
  float mu_after_ref = 0.0f;  ///< the fault-free run's at the same tick
  double recover_s = 0.0;    ///< last tick after t1 whose flags differ from the fault-free run's
                             ///< (or beta > 1 deg off while valid), minus t1
};
Score score(const std::vector<TickRow>& ref, const std::vector<TickRow>& run, double t0, double t1);

/// "10,14" of a code bit mask.
std::string codes_text(std::uint16_t codes);

}  // namespace fault
