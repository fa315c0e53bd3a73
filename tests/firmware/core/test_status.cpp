// Tests of the estimator's status word (betamu/core/status.hpp): each flag
// sits at its documented bit, so that a frame's four status bits are the
// word's nibble (the published bits: docs/can-protocol.md, "Frames betamu
// sends"), and the word holds nothing but the flags.
#include <cstdint>

#include "betamu/core/estimator.hpp"
#include "betamu/core/status.hpp"

#include <CppUTest/TestHarness.h>

using betamu::core::EstimatorOutputs;
using betamu::core::EstimatorStatus;

namespace {
// The value of a status with exactly one flag set by set.
template <typename Set>
std::uint32_t only(Set set) {
  EstimatorStatus s;
  set(s.flags);
  return s.value;
}
}  // namespace

TEST_GROUP(core_status){};

TEST(core_status, nothing_set_is_0) {
  LONGS_EQUAL(0, EstimatorStatus{}.value);
  LONGS_EQUAL(0, EstimatorOutputs{}.status.value);
}

// BETA_MU's bits in the order of byte 6 bits 4..7 (Degraded, bit 2, is the
// control task's), FRICTION_DETAIL's next, then the estimator's own.
TEST(core_status, each_flag_is_its_bit) {
  using F = EstimatorStatus::Flags;
  UNSIGNED_LONGS_EQUAL(1u << 0, only([](F& f) { f.beta_valid = true; }));
  UNSIGNED_LONGS_EQUAL(1u << 1, only([](F& f) { f.mu_identified = true; }));
  UNSIGNED_LONGS_EQUAL(1u << 3, only([](F& f) { f.tire_saturation = true; }));
  UNSIGNED_LONGS_EQUAL(1u << 4, only([](F& f) { f.lower_bound_valid = true; }));
  UNSIGNED_LONGS_EQUAL(1u << 5, only([](F& f) { f.mu_from_longitudinal = true; }));
  UNSIGNED_LONGS_EQUAL(1u << 6, only([](F& f) { f.mu_from_lateral = true; }));
  UNSIGNED_LONGS_EQUAL(1u << 7, only([](F& f) { f.mu_held = true; }));
  UNSIGNED_LONGS_EQUAL(1u << 8, only([](F& f) { f.numeric_guard = true; }));
  UNSIGNED_LONGS_EQUAL(1u << 9, only([](F& f) { f.speed_valid = true; }));
  UNSIGNED_LONGS_EQUAL(1u << 10, only([](F& f) { f.speed_from_ground = true; }));
}

// Setting a flag leaves the others; clearing it clears only its bit.
TEST(core_status, flags_are_independent) {
  EstimatorStatus s;
  s.flags.beta_valid = true;
  s.flags.mu_held = true;
  s.flags.speed_from_ground = true;
  UNSIGNED_LONGS_EQUAL(0x481u, s.value);
  s.flags.mu_held = false;
  UNSIGNED_LONGS_EQUAL(0x401u, s.value);
  CHECK_TRUE(s.flags.beta_valid);
  CHECK_FALSE(s.flags.mu_held);
}

// A frame's nibble: BETA_MU's is bits 0..3, FRICTION_DETAIL's bits 4..7.
TEST(core_status, frame_status_bits_are_the_frames_nibble) {
  EstimatorStatus s;
  s.flags.beta_valid = true;       // BETA_MU bit 0
  s.flags.tire_saturation = true;  // BETA_MU bit 3
  s.flags.mu_from_lateral = true;  // FRICTION_DETAIL bit 2
  s.flags.numeric_guard = true;    // neither frame's
  UNSIGNED_LONGS_EQUAL(0x9u, betamu::core::frame_status_bits(s.value, betamu::core::kBetaMuShift));
  UNSIGNED_LONGS_EQUAL(0x4u,
                       betamu::core::frame_status_bits(s.value, betamu::core::kFrictionDetailShift));
}
