// Not part of the ECU image: a deliberately double-precision program, linked
// like the image, so that the test ecu_no_double_helpers_detects proves that
// check_image.sh does find soft-float double helpers and names their callers.
#include <cstdint>

namespace {
volatile double g_in = 1.5;
volatile float g_out = 0.0f;
}  // namespace

__attribute__((noinline)) double betamu_canary_double_math(double x) { return x * 3.25 + 1.0 / x; }

int main() {
  g_out = static_cast<float>(betamu_canary_double_math(g_in));
  return 0;
}
