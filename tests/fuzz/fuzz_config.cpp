// Fuzz target: the vehicle-file loader (firmware/config, load_vehicle_string) on
// arbitrary bytes. In the host-fuzz preset toml++ is compiled into the loader
// and instrumented (CMakeLists.txt), so a fault inside the parser is found
// too. Invariants:
// - no crash, no undefined behaviour, no leak, in betamu's code or toml++'s;
// - a refused file returns false, leaves the parameters untouched and gives
//   "fuzz.toml: KEY: reason" or "fuzz.toml:LINE: reason" with LINE >= 1 and a
//   non-empty reason (every program then exits with status 2,
//   kExitBadInput; tests/tools/config checks that exit status);
// - an accepted file gives parameters inside the schema: every float finite
//   and within its (inclusive or exclusive) bounds as stored (float), every
//   integer within its range, every enum one of its names, a name of 1..31
//   characters, and a vehicle with wheel speeds or GROUND_SPEED.
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "betamu/config/loader.hpp"
#include "fuzz_support.hpp"

static_assert(betamu::config::kExitBadInput == 2, "betamu exits with 2 on a bad file");

namespace {

const std::string kFile = "fuzz.toml";

void check_error(const std::string& error) {
  FUZZ_CHECK(error.rfind(kFile + ":", 0) == 0, "error \"%s\"", error.c_str());
  std::size_t i = kFile.size() + 1;
  if (i < error.size() && error[i] == ' ') {
    // "FILE: KEY: reason" or "FILE: reason" (unreadable file)
    FUZZ_CHECK(error.size() > i + 1, "no reason: \"%s\"", error.c_str());
    return;
  }
  std::size_t digits = 0;
  unsigned long long line = 0;
  while (i < error.size() && error[i] >= '0' && error[i] <= '9') {
    line = line * 10u + static_cast<unsigned>(error[i] - '0');
    ++i;
    ++digits;
  }
  FUZZ_CHECK(digits > 0 && line >= 1, "no line: \"%s\"", error.c_str());
  FUZZ_CHECK(error.compare(i, 2, ": ") == 0 && error.size() > i + 2, "no reason: \"%s\"",
             error.c_str());
}

template <std::size_t N>
std::size_t count(const char* const (&)[N]) {
  return N;
}

void check_params(const betamu::Params& p) {
  const std::size_t len = strnlen(p.name, sizeof p.name);
  FUZZ_CHECK(len >= 1 && len < sizeof p.name, "name length %zu", len);
#define CHECK_F(s, k, m, req, def, lo, lox, hi, hix, unit, doc)                                  \
  FUZZ_CHECK(std::isfinite(p.m) && ((lox) ? p.m > (lo) : p.m >= (lo)) &&                       \
                 ((hix) ? p.m < (hi) : p.m <= (hi)),                                            \
             #s "." #k " = %.9g accepted outside %s%g, %g%s", static_cast<double>(p.m),         \
             (lox) ? "(" : "[", static_cast<double>(lo), static_cast<double>(hi), (hix) ? ")" : "]");
#define CHECK_U(s, k, m, req, def, lo, hi, unit, doc) \
  FUZZ_CHECK(p.m >= (lo) && p.m <= (hi), #s "." #k " = %u", static_cast<unsigned>(p.m));
#define CHECK_B(s, k, m, req, def, doc)
#define CHECK_E(s, k, m, def, names, doc) \
  FUZZ_CHECK(static_cast<std::size_t>(p.m) < count(names), #s "." #k " = %d", static_cast<int>(p.m));
  BETAMU_FLOAT_PARAMS(CHECK_F)
  BETAMU_UINT_PARAMS(CHECK_U)
  BETAMU_BOOL_PARAMS(CHECK_B)
  BETAMU_ENUM_PARAMS(CHECK_E)
#undef CHECK_F
#undef CHECK_U
#undef CHECK_B
#undef CHECK_E
  FUZZ_CHECK(p.inputs.wheel_speeds || p.inputs.ground_speed, "no speed source");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  betamu::Params p;
  std::memset(&p, 0xA5, sizeof p);  // sentinel: must stay untouched on failure
  betamu::Params sentinel;
  std::memcpy(&sentinel, &p, sizeof p);
  std::string error;
  std::vector<std::string> warnings;  // deprecated names: collected, not printed per input
  if (!betamu::config::load_vehicle_string(text, kFile, p, error, &warnings)) {
    check_error(error);
    FUZZ_CHECK(std::memcmp(&p, &sentinel, sizeof p) == 0, "refused file changed the parameters");
    return 0;
  }
  check_params(p);
  for (const std::string& w : warnings) {
    FUZZ_CHECK(w.rfind(std::string(kFile) + ": warning: ", 0) == 0 && w.find('\n') == std::string::npos,
               "warning not one line naming the file: %s", w.c_str());
  }
  return 0;
}
