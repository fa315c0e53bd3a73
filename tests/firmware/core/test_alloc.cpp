// A full estimation step allocates nothing: the core's sources are
// compiled into this binary with EIGEN_RUNTIME_NO_MALLOC (Eigen asserts on
// any heap use while set_is_malloc_allowed(false); Debug build: asserts on),
// and the global operator new and malloc family are replaced by counting
// versions. Outside CppUTest (its leak detector overloads operator new) and
// outside the sanitizer build (platform-facts.md): a plain main, exit status.
#include <malloc.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "betamu/core/estimator.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
}

namespace {
bool g_armed = false;
unsigned long g_count = 0;
void note() {
  if (g_armed) ++g_count;
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
}

void* operator new(std::size_t n) {
  note();
  void* p = __libc_malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }

using namespace betamu;
using namespace betamu::core;

namespace {
int failures = 0;
void check(bool ok, const char* what) {
  if (!ok) {
    std::printf("FAIL: %s\n", what);
    ++failures;
  }
}

// Inputs of tick k: straight, traction, a corner at the limit, reversing,
// standstill, and invalid, NaN and extreme values, so that every branch of
// the step runs (mu identification, lateral solution, offsets, speed modes).
EstimatorInputs inputs(int k) {
  EstimatorInputs in;
  in.time_us = 10000ull * static_cast<unsigned>(k + 1);
  const float t = 0.01f * static_cast<float>(k);
  const int phase = (k / 300) % 6;
  float v = phase == 4 ? 0.0f : (phase == 3 ? -5.0f : 20.0f);
  in.road_wheel_angle_rad = phase == 2 ? 0.06f * std::sin(0.5f * t) : 0.0f;
  in.yaw_rate_radps = phase == 2 ? v * in.road_wheel_angle_rad / 2.3f : 0.0f;
  in.lat_accel_mps2 = v * in.yaw_rate_radps;
  in.long_accel_mps2 = phase == 1 ? 4.0f : 0.0f;
  for (int i = 0; i < 4; ++i) {
    in.wheel_speed_radps[i] = v * (phase == 1 ? 1.03f : 1.0f) / 0.28f;
    in.motor_current_a[i] = phase == 1 ? 200.0f : 5.0f;
    in.wheel_speed_valid[i] = in.motor_current_valid[i] = true;
  }
  in.yaw_rate_valid = in.lat_accel_valid = in.long_accel_valid = in.steering_valid = true;
  if (phase == 5) {
    const int j = k % 5;
    if (j == 0) in.yaw_rate_radps = NAN;
    if (j == 1) in.lat_accel_mps2 = INFINITY;
    if (j == 2) in.wheel_speed_radps[1] = 1.0e9f;
    if (j == 3) in.steering_valid = false;
    if (j == 4) in.motor_current_a[2] = -NAN;
  }
  return in;
}
}  // namespace

int main() {
  // The counter works.
  g_armed = true;
  int* probe = new int(1);
  void* probe2 = std::malloc(16);
  g_armed = false;
  check(g_count == 2, "the counting operator new and malloc see allocations");
  delete probe;
  std::free(probe2);
  g_count = 0;

  Params variants[3] = {default_params(), default_params(), default_params()};
  variants[1].observer.gain = GainStructure::Paper;
  variants[2].observer.model = ObserverModel::Linear;
  const int n = 1800;
  for (const Params& p : variants) {
    static Estimator est;  // init may do anything; nothing after it
    est.init(p);
    EstimatorOutputs out;
    g_armed = true;
    Eigen::internal::set_is_malloc_allowed(false);
    bool finite_all = true;
    for (int k = 0; k < n; ++k) {
      est.step(inputs(k), out);
      finite_all = finite_all && std::isfinite(out.beta_rad) && std::isfinite(out.mu);
    }
    Eigen::internal::set_is_malloc_allowed(true);
    g_armed = false;
    check(finite_all, "outputs finite");
  }
  std::printf("%lu allocations in %d estimation steps (3 configurations)\n", g_count, 3 * n);
  check(g_count == 0, "no allocation in a step");
  if (failures == 0) std::printf("OK (alloc)\n");
  return failures == 0 ? 0 : 1;
}
