// A tiny test runner for the ECU image (no CppUTest for arm-none-eabi): each
// case gets a Context, checks record failures with file and line, run_tests()
// prints one line per case and a CppUTest-like summary, and returns true when
// every case passed.
#pragma once

#include <cstdint>

namespace betamu::ecu {

class Context {
 public:
  explicit Context(const char* test_name) : name_(test_name) {}
  /// Records a failure (and prints it) when ok is false. Returns ok.
  bool check(bool ok, const char* expr, const char* file, int line);
  /// |actual - expected| <= tolerance, both finite.
  bool near(float actual, float expected, float tolerance, const char* expr, const char* file,
            int line);
  std::uint32_t failures() const { return failures_; }
  std::uint32_t checks() const { return checks_; }

 private:
  const char* name_;
  std::uint32_t failures_ = 0;
  std::uint32_t checks_ = 0;
};

#define ECU_CHECK(ctx, cond) (ctx).check((cond), #cond, __FILE__, __LINE__)
#define ECU_NEAR(ctx, actual, expected, tol) \
  (ctx).near((actual), (expected), (tol), #actual " ~ " #expected, __FILE__, __LINE__)

struct TestCase {
  const char* name;
  void (*fn)(Context&);
};

bool run_tests(const TestCase* cases, std::uint32_t count);

}  // namespace betamu::ecu
