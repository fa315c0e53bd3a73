// JSON string literals for the host programs' machine-readable outputs.
// Host only (std::string); never on the ECU.
#pragma once

#include <cstdio>
#include <string>

namespace betamu::json {

/// `s` as a JSON string literal (RFC 8259, section 7): the quotation mark and
/// the reverse solidus escaped, every control character below U+0020 as
/// \u00XX; every other byte copied, so UTF-8 text stays UTF-8.
inline std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      o += '\\';
      o += ch;
    } else if (c < 0x20u) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      o += buf;
    } else {
      o += ch;
    }
  }
  return o + "\"";
}

}  // namespace betamu::json
