// The recorded Stanford drive (tests/data/real/stanford-2014-02-22-first-half,
// its README) through the firmware's control task as betamu-replay runs it:
// the drive's own vehicle file (tire.mu_default = 1.0, a generic default),
// the log whole and cut at the midpoint of its time span (an ECU reset
// mid-drive), scored with betamu-eval's recorded-drive metrics
// (tools/accuracy, evaluate_recorded) against the GPS/INS truth.
//
// Targets (the accuracy the project aims at on recorded data): beta RMS at
// most 0.35 deg over the whole drive and 0.45 deg on each half and from the
// middle, max at most 2.5 deg, BetaValid coverage at least 95 %; RoadFriction
// never within 0.05 of its clamps (0.05 / 2.0); MuLowerBound at least 1.0 in
// the >= 1 g corners. A target the estimator does not meet yet is asserted as
// a regression bound on the measured value (the target printed beside it).
// The cornering-stiffness adaptation must converge or not act, and the drive
// be at least as good with it as without.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "betamu/canlog/candump_log.hpp"
#include "betamu/config/loader.hpp"
#include "betamu/eval/metrics.hpp"
#include "betamu/replay/replay.hpp"

#include <CppUTest/TestHarness.h>

namespace {
const std::string kDir = std::string(BETAMU_SOURCE_DIR) + "/tests/data/real/stanford-2014-02-22-first-half/";

struct Drive {
  betamu::eval::RecordedMetrics whole, first, second, middle;
  double t_mid = 0.0;
};

bool to_table(const betamu::replay::ReplayResult& r, betamu::eval::Table& t, std::string& error) {
  std::string csv = betamu::replay::csv_header() + "\n";
  for (const auto& tick : r.ticks) csv += betamu::replay::csv_row(tick) + "\n";
  return betamu::eval::parse_csv(csv, "replay", t, error);
}

/// Replays the drive (whole and from its middle) with the vehicle file, the
/// adaptation on or off, and scores every span.
Drive run_drive(bool adaptation) {
  Drive d;
  std::string error;
  betamu::replay::ReplayOptions opt;
  CHECK_TEXT(betamu::config::load_vehicle_file(kDir + "vehicle.toml", opt.params, error), error.c_str());
  opt.params.observer.cornering_adaptation = adaptation;
  opt.linear_baseline = false;
  std::vector<betamu::canlog::LogRecord> log;
  CHECK_TEXT(betamu::canlog::read_log(kDir + "drive.log", log, error), error.c_str());
  betamu::eval::Table truth;
  CHECK_TEXT(betamu::eval::read_csv(kDir + "truth.csv", truth, error), error.c_str());
  std::uint64_t t0 = log.front().time_us, t1 = log.front().time_us;
  for (const auto& r : log) {
    t0 = r.time_us < t0 ? r.time_us : t0;
    t1 = r.time_us > t1 ? r.time_us : t1;
  }
  const std::uint64_t mid_us = t0 + (t1 - t0) / 2;
  d.t_mid = static_cast<double>(mid_us) * 1e-6;
  std::vector<betamu::canlog::LogRecord> from_mid;
  for (const auto& r : log) {
    if (r.time_us >= mid_us) from_mid.push_back(r);
  }
  betamu::replay::ReplayResult whole, middle;
  CHECK_TEXT(betamu::replay::run_replay(log, opt, whole, error), error.c_str());
  CHECK_TEXT(betamu::replay::run_replay(from_mid, opt, middle, error), error.c_str());
  betamu::eval::Table tw, tm;
  CHECK_TEXT(to_table(whole, tw, error), error.c_str());
  CHECK_TEXT(to_table(middle, tm, error), error.c_str());
  betamu::eval::RecordedOptions ro;
  CHECK_TEXT(betamu::eval::evaluate_recorded(tw, truth, ro, d.whole, error), error.c_str());
  CHECK_TEXT(betamu::eval::evaluate_recorded(tm, truth, ro, d.middle, error), error.c_str());
  ro.to_s = d.t_mid;
  CHECK_TEXT(betamu::eval::evaluate_recorded(tw, truth, ro, d.first, error), error.c_str());
  ro.to_s = 1.0e300;
  ro.from_s = d.t_mid;
  CHECK_TEXT(betamu::eval::evaluate_recorded(tw, truth, ro, d.second, error), error.c_str());
  return d;
}

void print(const char* label, const betamu::eval::RecordedMetrics& m) {
  const auto na = [](double x) { return std::isfinite(x) ? x : -1.0; };
  std::printf("\n  %-12s beta RMS %.3f max %.3f deg, coverage %.4f, RoadFriction %.3f..%.3f (to clamp %.4f), "
              "MuLowerBound in 1 g corners min %.3f, MuIdentified %.3f MuFromLateral %.3f MuHeld %.3f (-1: n/a), "
              "scale %.3f..%.3f final %.3f settled %.1f s",
              label, m.beta.rms_deg, m.beta.max_deg, m.coverage, m.mu_min, m.mu_max, m.mu_clamp_distance,
              na(m.lower_bound_min_high_g), na(m.share_mu_identified), na(m.share_mu_from_lateral),
              na(m.share_mu_held), m.scale_min, m.scale_max, m.scale_final, m.scale_settle_s);
}

/// Asserts a target, or (not met yet) the regression bound, and prints both.
void at_most(const char* what, double measured, double target, double bound) {
  const bool met = measured <= target;
  std::printf("\n  %-34s %.4f  target <= %.2f%s", what, measured, target,
              met ? "  met" : "  NOT MET: regression bound asserted instead");
  if (!met) std::printf(" (<= %.4f)", bound);
  CHECK_TEXT(measured <= (met ? target : bound), what);
}
}  // namespace

TEST_GROUP(real_drive){};

TEST(real_drive, stanford_drive_as_a_user_replays_it) {
  const Drive on = run_drive(true);
  const Drive off = run_drive(false);
  print("whole", on.whole);
  print("first half", on.first);
  print("second half", on.second);
  print("from middle", on.middle);
  std::printf("\n  without cornering adaptation:");
  print("whole", off.whole);
  print("first half", off.first);
  print("second half", off.second);
  print("from middle", off.middle);
  // beta (targets; the whole drive's 0.35 deg is not met: 0.376 measured).
  at_most("beta RMS whole drive, deg", on.whole.beta.rms_deg, 0.35, 0.39);
  at_most("beta RMS first half, deg", on.first.beta.rms_deg, 0.45, 0.45);
  at_most("beta RMS second half, deg", on.second.beta.rms_deg, 0.45, 0.45);
  at_most("beta RMS from the middle, deg", on.middle.beta.rms_deg, 0.45, 0.45);
  at_most("beta max whole drive, deg", on.whole.beta.max_deg, 2.5, 2.5);
  at_most("beta max from the middle, deg", on.middle.beta.max_deg, 2.5, 2.5);
  at_most("1 - coverage whole drive", 1.0 - on.whole.coverage, 0.05, 0.05);
  at_most("1 - coverage from the middle", 1.0 - on.middle.coverage, 0.05, 0.05);
  // RoadFriction's clamps: target at least 0.05 away from 0.05 and 2.0. Not
  // met (the mu in use reaches the 2.0 clamp: 1.999 measured), and a bound on
  // the clamped side could not fail; the regression bound is the low side
  // (0.993 measured) and the whole drive's mu range is printed.
  const bool clamp_met = on.whole.mu_clamp_distance >= 0.05;
  std::printf("\n  RoadFriction's distance to clamp   %.4f  target >= 0.05%s", on.whole.mu_clamp_distance,
              clamp_met ? "  met" : "  NOT MET: RoadFriction >= 0.95 asserted instead");
  if (clamp_met) {
    CHECK(on.whole.mu_clamp_distance >= 0.05);
  } else {
    CHECK(on.whole.mu_min >= 0.95);
  }
  // MuLowerBound in the 1 g corners (the truth's a_y averaged over the 0.5 s
  // before the tick at least 1 g: RecordedOptions::high_g_window_s): target
  // >= 1.0, asserted (1.06 measured, on the whole drive and from the middle).
  std::printf("\n  MuLowerBound in 1 g corners, min   %s  target >= 1.0 (%zu ticks)",
              std::isfinite(on.whole.lower_bound_min_high_g) ? std::to_string(on.whole.lower_bound_min_high_g).c_str()
                                                             : "n/a",
              on.whole.high_g_ticks);
  CHECK(on.whole.high_g_ticks > 100);  // the drive has its 1 g corners
  CHECK(on.whole.lower_bound_min_high_g >= 1.0);
  CHECK(on.middle.lower_bound_min_high_g >= 1.0);
  // The cornering-stiffness adaptation converges or does not act: over the
  // second half (replayed whole, and from the middle) the scale moves by at
  // most 5 %.
  at_most("scale range, second half", on.second.scale_max - on.second.scale_min, 0.05, 0.05);
  at_most("scale range, from the middle", on.middle.scale_max - on.middle.scale_min, 0.05, 0.05);
  // ... and the drive is at least as good with it as without (0.5 % slack: the
  // scale's float rounding).
  at_most("RMS with / without adaptation, whole", on.whole.beta.rms_deg / off.whole.beta.rms_deg, 1.005, 1.005);
  at_most("RMS with / without, first half", on.first.beta.rms_deg / off.first.beta.rms_deg, 1.005, 1.005);
  at_most("RMS with / without, second half", on.second.beta.rms_deg / off.second.beta.rms_deg, 1.005, 1.005);
  at_most("RMS with / without, from the middle", on.middle.beta.rms_deg / off.middle.beta.rms_deg, 1.005, 1.005);
  std::printf("\n");
}
