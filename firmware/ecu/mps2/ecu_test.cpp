#include "ecu_test.hpp"

#include <cmath>

#include "semihosting.hpp"

namespace betamu::ecu {

bool Context::check(bool ok, const char* expr, const char* file, int line) {
  ++checks_;
  if (!ok) {
    ++failures_;
    Line().str(file).str(":").i64(line).str(": ").str(name_).str(": check failed: ").str(expr)
        .flush();
  }
  return ok;
}

bool Context::near(float actual, float expected, float tolerance, const char* expr,
                   const char* file, int line) {
  const bool ok = std::isfinite(actual) && std::isfinite(expected) &&
                  std::fabs(actual - expected) <= tolerance;
  if (!ok) {
    // Print the values with 6 decimals for the diagnosis.
    Line().str(file).str(":").i64(line).str(": ").str(name_).str(": ").str(expr).str(": got ")
        .fixed(actual, 6).str(", expected ").fixed(expected, 6).str(" +- ").fixed(tolerance, 6)
        .flush();
  }
  return check(ok, expr, file, line);
}

bool run_tests(const TestCase* cases, std::uint32_t count) {
  std::uint32_t failed = 0;
  std::uint32_t checks = 0;
  for (std::uint32_t i = 0; i < count; ++i) {
    Context ctx(cases[i].name);
    cases[i].fn(ctx);
    checks += ctx.checks();
    if (ctx.failures() != 0u || ctx.checks() == 0u) {
      ++failed;
      Line().str("TEST ").str(cases[i].name).str(": FAILED (").u64(ctx.failures())
          .str(" of ").u64(ctx.checks()).str(" checks)").flush();
    } else {
      Line().str("TEST ").str(cases[i].name).str(": ok (").u64(ctx.checks()).str(" checks)")
          .flush();
    }
  }
  if (failed == 0u) {
    Line().str("OK (").u64(count).str(" tests, ").u64(count).str(" ran, ").u64(checks)
        .str(" checks, 0 failures)").flush();
  } else {
    Line().str("Errors (").u64(failed).str(" failures, ").u64(count).str(" tests, ").u64(checks)
        .str(" checks)").flush();
  }
  return failed == 0u;
}

}  // namespace betamu::ecu
