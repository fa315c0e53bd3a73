// The fault catalogue (docs/plausibility.md, "Fault catalogue"): every fault
// injected into the frames of the 80 km/h lane change (fig4_lane_change, the
// faults from 2.5 s, in the maneuver), the control task run in process, and
// the outputs compared tick by tick with the fault-free run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "catalogue.hpp"
#include "fault_harness.hpp"
// CppUTest last (its leak-detecting new must not meet the standard headers).
#include "CppUTest/TestHarness.h"

namespace {

fault::Base make(bool ground_speed) {
  fault::Base b;
  std::string err;
  if (!fault::make_base("fig4_lane_change", ground_speed, b, err)) FAIL(err.c_str());
  return b;
}

// Detection limits (docs/plausibility.md, "Detection limits"): faults below
// every bound that holds at any maneuver, or outside the states the rules
// need, in this lane change. They do not meet the acceptance; each is held to
// its measured number of silent ticks off by > 1 deg (a regression bound:
// measured + 20 %), so that a change that makes them worse fails and one
// that fixes them shows here.
struct Limit {
  const char* name;
  int silent_bad_ticks;  ///< measured
};
const Limit kLimits[] = {
    {"steering stuck", 86},
    {"yaw rate bias +0.3 rad/s", 118},
    {"lat accel bias +1 m/s^2", 36},
    {"lat accel bias +5 m/s^2", 146},
    {"steering bias +0.5 rad (handwheel)", 65},
    {"yaw rate scale x1.2", 24},
    {"steering scale x1.2", 49},
};
const Limit* limit_of(const char* name) {
  for (const Limit& l : kLimits) {
    if (std::string(l.name) == name) return &l;
  }
  return nullptr;
}

const char* kind_name(fault::Kind k) {
  return k == fault::Kind::Frame ? "frame" : (k == fault::Kind::Sensor ? "sensor" : "critical");
}

}  // namespace

TEST_GROUP(fault_catalogue){};

// The fault-free runs raise no code at all after the start-up (no
// plausibility code anywhere).
TEST(fault_catalogue, fault_free_runs_raise_no_plausibility_code) {
  for (bool gs : {false, true}) {
    const fault::Base b = make(gs);
    std::uint16_t codes = 0;
    for (const fault::TickRow& r : b.ref) codes = static_cast<std::uint16_t>(codes | r.active);
    UNSIGNED_LONGS_EQUAL_TEXT(0u, codes & 0xFC00u, fault::codes_text(codes).c_str());
    CHECK(b.ref.back().beta_valid);
  }
}

// Every entry: the acceptance of docs/plausibility.md. Prints the table.
TEST(fault_catalogue, every_fault_within_the_acceptance) {
  std::printf("\n| fault | kind | codes | excluded | detect s | silent bad ticks | of them after the window | valid >2deg ticks | max beta err valid deg | recover s | mu_model 0.1 s after (fault-free) |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  const fault::Base bases[2] = {make(false), make(true)};
  std::string failures;
  for (const fault::Entry& e : fault::catalogue()) {
    const fault::Base& b = bases[e.ground_speed ? 1 : 0];
    fault::Frames f = b.frames;
    e.inject(f);
    const std::vector<fault::TickRow> r = fault::run(b.p, f);
    const fault::Score s = fault::score(b.ref, r, e.t0, e.t1);
    std::printf("| %s | %s | %s | 0x%03x | %.2f | %d | %d | %d | %.2f | %.2f | %.2f (%.2f) |\n", e.name,
                kind_name(e.kind), fault::codes_text(s.codes).c_str(), s.excluded, s.detect_s, s.silent_bad_ticks,
                s.silent_after_ticks, s.valid_bad2_ticks, s.max_beta_err_valid_deg, s.recover_s,
                static_cast<double>(s.mu_after), static_cast<double>(s.mu_after_ref));
    // At most 200 ms (20 ticks) silent and off by > 1 deg or 10 % + 0.5 m/s.
    bool ok = s.silent_bad_ticks <= 20;
    if (e.kind == fault::Kind::Critical) {
      // IMU, steering, every speed source: at most 200 ms plus the detection
      // time valid with beta > 2 deg off.
      const int det = s.detect_s >= 0.0 ? static_cast<int>(s.detect_s * 100.0 + 0.5) : 0;
      ok = ok && s.valid_bad2_ticks <= 20 + det;
    }
    // Recovery: flags (and beta within 1 deg) as the fault-free run's within
    // the hysteresis 0.5 s plus BetaValid's 200 ms after the last faulty
    // sample, which the estimator sees up to two periods after the fault's
    // window (the control task's one-period alignment, docs/control-task.md):
    // 0.5 + 0.2 + 0.02 s, plus one period for the tick grid.
    ok = ok && s.recover_s <= 0.73 + 1e-9;
    if (const Limit* l = limit_of(e.name)) {
      // A documented detection limit: held to its measured bound.
      ok = s.silent_bad_ticks <= l->silent_bad_ticks + l->silent_bad_ticks / 5 + 2 && s.recover_s <= 1.2;
    }
    if (!ok) failures += std::string(e.name) + "; ";
  }
  STRCMP_EQUAL("", failures.c_str());
}

// Three of the detection limits are the mu identification's: with it off
// (observer.mu_identification and mu_lateral false, in the fault-free and the
// faulted run alike, mu fixed at the vehicle file's) the steering's bias and
// scale error and the yaw rate's scale error meet the acceptance (measured: no
// silent tick > 1 deg, at most 0.95, 0.33 and 0.84 deg), while with it on they
// leave 65, 49 and 24 silent ticks through the mu the identification takes
// from the faulty samples (docs/plausibility.md, "Where the silent ticks
// lie"). The LatAccel +1 m/s^2 bias is not among them: with mu fixed its
// error falls inside the fault's window instead (47 silent ticks, printed).
TEST(fault_catalogue, three_detection_limits_are_the_mu_identifications) {
  fault::Base b = make(false);
  b.p.observer.mu_identification = false;
  b.p.observer.mu_lateral = false;
  b.ref = fault::run(b.p, b.frames);
  int seen = 0;
  for (const fault::Entry& e : fault::catalogue()) {
    const std::string n = e.name;
    const bool mu_limit = n == "steering bias +0.5 rad (handwheel)" || n == "steering scale x1.2" ||
                          n == "yaw rate scale x1.2";
    if (!mu_limit && n != "lat accel bias +1 m/s^2") continue;
    ++seen;
    fault::Frames f = b.frames;
    e.inject(f);
    const fault::Score s = fault::score(b.ref, fault::run(b.p, f), e.t0, e.t1);
    std::printf("\nmu identification off: %s: %d silent ticks (%d after the window), max %.2f deg", e.name,
                s.silent_bad_ticks, s.silent_after_ticks, s.max_beta_err_valid_deg);
    if (mu_limit) {  // the acceptance (the LatAccel bias only printed, for the contrast)
      CHECK_TEXT(s.silent_bad_ticks <= 20 && s.valid_bad2_ticks <= 20, e.name);
    }
  }
  std::printf("\n");
  LONGS_EQUAL(4, seen);
}

// A forward jump of the task's clock by 1 s in the lane change (tick 300, 3 s),
// the receive times jumping with it: the frames after it resynchronise their
// counters (a gap > 100 ms), and within 200 ms everything is as in the
// fault-free run, beta within 1 deg. (The
// backward jump's handling in rx_check and the control task is another
// change's; its assertion lives with it.)
TEST(fault_catalogue, forward_time_jump_recovers_within_200_ms) {
  const fault::Base b = make(false);
  fault::TimeJump j;
  j.at = 300;
  j.shift_us = 1000000;
  const std::vector<fault::TickRow> r = fault::run(b.p, b.frames, &j);
  CHECK_EQUAL(b.ref.size(), r.size());
  std::size_t back = 0;
  for (std::size_t k = 300; k < r.size(); ++k) {
    if (r[k].beta_valid && r[k].code == 0 && !r[k].degraded) {
      back = k;
      break;
    }
  }
  CHECK(back >= 300 && back <= 320);
  double worst = 0.0;
  for (std::size_t k = back; k < r.size(); ++k) {
    CHECK_EQUAL(b.ref[k].beta_valid, r[k].beta_valid);
    UNSIGNED_LONGS_EQUAL(b.ref[k].code, r[k].code);
    worst = std::max(worst, std::fabs(static_cast<double>(r[k].beta_rad - b.ref[k].beta_rad)));
  }
  CHECK(worst * 180.0 / 3.14159265358979 < 1.0);
}
