// Fuzz target: the DBC reader (tools/canlog, betamu::canlog::parse_dbc) on
// arbitrary text. Invariants:
// - no crash, no undefined behaviour, no leak, no unbounded time;
// - failure: the error is "LINE: reason" with LINE between 1 and the number
//   of lines of the text;
// - success: every message has dlc <= 64, an 11-bit id <= 0x7FF (29-bit <=
//   0x1FFFFFFF), unique ids and names; every signal has length 1..64, fits in
//   its message (Intel: start + length <= 8 dlc; Motorola: start < 8 dlc), a
//   unique name in its message and finite factor, offset, minimum and maximum.
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>

#include "betamu/canlog/dbc.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  betamu::canlog::Dbc dbc;
  std::string error;
  if (!betamu::canlog::parse_dbc(text, dbc, error)) {
    std::size_t lines = 1;
    for (char c : text) lines += c == '\n' ? 1u : 0u;
    const std::size_t colon = error.find(": ");
    FUZZ_CHECK(colon != std::string::npos && colon > 0, "error \"%s\"", error.c_str());
    for (std::size_t i = 0; i < colon; ++i) {
      FUZZ_CHECK(error[i] >= '0' && error[i] <= '9', "error \"%s\"", error.c_str());
    }
    const unsigned long line = std::strtoul(error.substr(0, colon).c_str(), nullptr, 10);
    FUZZ_CHECK(line >= 1 && line <= lines, "line %lu of %zu", line, lines);
    FUZZ_CHECK(colon + 2 < error.size(), "empty reason");
    return 0;
  }
  for (std::size_t i = 0; i < dbc.messages.size(); ++i) {
    const betamu::canlog::DbcMessage& m = dbc.messages[i];
    FUZZ_CHECK(m.dlc <= 64u, "dlc %u", m.dlc);
    FUZZ_CHECK(m.id <= (m.extended ? 0x1FFFFFFFu : 0x7FFu), "id 0x%X", m.id);
    for (std::size_t j = 0; j < i; ++j) {
      const betamu::canlog::DbcMessage& o = dbc.messages[j];
      FUZZ_CHECK(!(o.id == m.id && o.extended == m.extended), "duplicate id 0x%X", m.id);
      FUZZ_CHECK(o.name != m.name, "duplicate name %s", m.name.c_str());
    }
    for (std::size_t k = 0; k < m.signals.size(); ++k) {
      const betamu::canlog::DbcSignal& s = m.signals[k];
      FUZZ_CHECK(s.length >= 1u && s.length <= 64u, "length %u", s.length);
      const std::uint64_t bits = 8ull * m.dlc;
      FUZZ_CHECK(s.little_endian ? s.start_bit + static_cast<std::uint64_t>(s.length) <= bits
                                 : s.start_bit < bits,
                 "%s does not fit", s.name.c_str());
      FUZZ_CHECK(std::isfinite(s.factor) && std::isfinite(s.offset) && std::isfinite(s.minimum) &&
                     std::isfinite(s.maximum),
                 "%s: a non-finite factor, offset, minimum or maximum", s.name.c_str());
      for (std::size_t l = 0; l < k; ++l) {
        FUZZ_CHECK(m.signals[l].name != s.name, "duplicate signal %s", s.name.c_str());
      }
    }
  }
  return 0;
}
