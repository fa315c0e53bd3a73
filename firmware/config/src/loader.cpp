#include "betamu/config/loader.hpp"
#include "betamu/config/data_dir.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

namespace betamu::config {
namespace {

struct Ctx {
  const std::string& file;
  std::string& error;
  bool fail(const std::string& key, const std::string& reason) {
    error = file + ": " + key + ": " + reason;
    return false;
  }
};

const char* type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    default: return "nothing";
  }
}

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

const toml::node* lookup(const toml::table& root, const char* section, const char* key) {
  const toml::node* sec = root.get(section);
  if (sec == nullptr || !sec->is_table()) {
    return nullptr;
  }
  return sec->as_table()->get(key);
}

bool read_float(Ctx& c, const toml::table& root, const char* section, const char* key,
                bool required, float& dst, float lo, bool lo_excl, float hi, bool hi_excl) {
  const std::string name = std::string(section) + "." + key;
  const toml::node* n = lookup(root, section, key);
  if (n == nullptr) {
    return required ? c.fail(name, "missing required key") : true;
  }
  double v = 0.0;
  if (const auto* i = n->as_integer()) {
    v = static_cast<double>(i->get());
  } else if (const auto* f = n->as_floating_point()) {
    v = f->get();
  } else {
    return c.fail(name, std::string("expected a number, got ") + type_name(*n));
  }
  if (std::isnan(v)) {
    return c.fail(name, "NaN is not a valid value");
  }
  if (!std::isfinite(v)) {
    return c.fail(name, "value must be finite");
  }
  // The value is stored as a float and the schema's bounds are floats: the
  // bounds apply to the float the file's value becomes (the double 0.05 is
  // below the float 0.05f, yet both are the documented bound). Beyond the
  // float range a value is out of every range (all bounds are finite floats).
  const auto range_text = [&]() {
    return std::string(lo_excl ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_excl ? ")" : "]");
  };
  if (std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
    return c.fail(name, "value " + fmt(v) + " out of range " + range_text());
  }
  const float fv = static_cast<float>(v);
  const bool below = lo_excl ? !(fv > lo) : !(fv >= lo);
  const bool above = hi_excl ? !(fv < hi) : !(fv <= hi);
  if (below || above) {
    // Enough digits that a value just beyond a bound does not print as the bound.
    std::string shown = fmt(v);
    for (int digits = 7; digits <= 17 && (shown == fmt(lo) || shown == fmt(hi)); ++digits) {
      std::ostringstream s;
      s.precision(digits);
      s << v;
      shown = s.str();
    }
    return c.fail(name, "value " + shown + " out of range " + range_text());
  }
  dst = fv;
  return true;
}

bool read_uint(Ctx& c, const toml::table& root, const char* section, const char* key,
               bool required, std::uint32_t& dst, std::uint32_t lo, std::uint32_t hi) {
  const std::string name = std::string(section) + "." + key;
  const toml::node* n = lookup(root, section, key);
  if (n == nullptr) {
    return required ? c.fail(name, "missing required key") : true;
  }
  const auto* i = n->as_integer();
  if (i == nullptr) {
    return c.fail(name, std::string("expected an integer, got ") + type_name(*n));
  }
  const std::int64_t v = i->get();
  if (v < static_cast<std::int64_t>(lo) || v > static_cast<std::int64_t>(hi)) {
    return c.fail(name, "value " + std::to_string(v) + " out of range [" + std::to_string(lo) +
                            ", " + std::to_string(hi) + "]");
  }
  dst = static_cast<std::uint32_t>(v);
  return true;
}

bool read_bool(Ctx& c, const toml::table& root, const char* section, const char* key,
               bool required, bool& dst) {
  const std::string name = std::string(section) + "." + key;
  const toml::node* n = lookup(root, section, key);
  if (n == nullptr) {
    return required ? c.fail(name, "missing required key") : true;
  }
  const auto* b = n->as_boolean();
  if (b == nullptr) {
    return c.fail(name, std::string("expected a boolean (true or false), got ") + type_name(*n));
  }
  dst = b->get();
  return true;
}

template <typename E, std::size_t N>
bool read_enum(Ctx& c, const toml::table& root, const char* section, const char* key, E& dst,
               const char* const (&names)[N]) {
  const std::string name = std::string(section) + "." + key;
  const toml::node* n = lookup(root, section, key);
  if (n == nullptr) {
    return true;  // every enum key is optional
  }
  const auto* s = n->as_string();
  std::string allowed;
  for (std::size_t i = 0; i < N; ++i) {
    allowed += (i ? ", " : "") + std::string("\"") + names[i] + "\"";
  }
  if (s == nullptr) {
    return c.fail(name, "expected a string, one of " + allowed);
  }
  for (std::size_t i = 0; i < N; ++i) {
    if (s->get() == names[i]) {
      dst = static_cast<E>(i);
      return true;
    }
  }
  return c.fail(name, "unknown value \"" + s->get() + "\", expected one of " + allowed);
}

/// Whether "section.key" is a key of the schema (no allocation: tests run
/// under CppUTest's leak detector).
bool is_known_key(const std::string& full) {
  if (full == "vehicle.name") return true;
#define BETAMU_KEY_F(s, key, m, req, def, lo, lox, hi, hix, unit, doc) if (full == #s "." #key) return true;
#define BETAMU_KEY_U(s, key, m, req, def, lo, hi, unit, doc) if (full == #s "." #key) return true;
#define BETAMU_KEY_B(s, key, m, req, def, doc) if (full == #s "." #key) return true;
#define BETAMU_KEY_E(s, key, m, def, names, doc) if (full == #s "." #key) return true;
#define BETAMU_KEY_A(s, key, m, fallback, doc) if (full == #s "." #key) return true;
  BETAMU_FLOAT_PARAMS(BETAMU_KEY_F)
  BETAMU_UINT_PARAMS(BETAMU_KEY_U)
  BETAMU_BOOL_PARAMS(BETAMU_KEY_B)
  BETAMU_ENUM_PARAMS(BETAMU_KEY_E)
  BETAMU_AXLE_PARAMS(BETAMU_KEY_A)
#undef BETAMU_KEY_F
#undef BETAMU_KEY_U
#undef BETAMU_KEY_B
#undef BETAMU_KEY_E
#undef BETAMU_KEY_A
  return false;
}

bool check_unknown(Ctx& c, const toml::table& root) {
  for (const auto& [sk, sv] : root) {
    const std::string sec(sk.str());
    if (sec != "vehicle" && sec != "wheel" && sec != "tire" && sec != "inputs" &&
        sec != "observer" && sec != "mu" && sec != "speed" && sec != "offsets") {
      return c.fail(sec, "unknown section or key");
    }
    if (!sv.is_table()) {
      return c.fail(sec, "expected a table [" + sec + "]");
    }
    for (const auto& [k, v] : *sv.as_table()) {
      (void)v;
      const std::string full = sec + "." + std::string(k.str());
      if (!is_known_key(full)) {
        return c.fail(full, "unknown key");
      }
    }
  }
  return true;
}

/// Whether two scalar values are the same (an integer equals the float of
/// its value; tables and arrays never match: no key of the schema is one).
bool same_scalar(const toml::node& a, const toml::node& b) {
  const auto number = [](const toml::node& n, double& v) {
    if (const auto* i = n.as_integer()) {
      v = static_cast<double>(i->get());
      return true;
    }
    if (const auto* f = n.as_floating_point()) {
      v = f->get();
      return true;
    }
    return false;
  };
  double x = 0.0, y = 0.0;
  if (number(a, x) && number(b, y)) return x == y;
  if (a.is_boolean() && b.is_boolean()) return a.as_boolean()->get() == b.as_boolean()->get();
  if (a.is_string() && b.is_string()) return a.as_string()->get() == b.as_string()->get();
  return false;
}

/// Deprecated names (BETAMU_DEPRECATED_KEYS): each one given is read as its
/// new key (moved there in root) with a one-line warning; given beside its
/// new key it must agree with it.
bool migrate_deprecated(Ctx& c, toml::table& root, std::vector<std::string>& warnings) {
  struct Alias {
    const char* old_section;
    const char* old_key;
    const char* section;
    const char* key;
  };
  static constexpr Alias kAliases[] = {
#define BETAMU_ALIAS_ROW(os, ok, s, k) {#os, #ok, #s, #k},
      BETAMU_DEPRECATED_KEYS(BETAMU_ALIAS_ROW)
#undef BETAMU_ALIAS_ROW
  };
  for (const Alias& a : kAliases) {
    toml::table* old_sec = root.get_as<toml::table>(a.old_section);
    if (old_sec == nullptr) continue;
    const toml::node* old_node = old_sec->get(a.old_key);
    if (old_node == nullptr) continue;
    const std::string old_name = std::string(a.old_section) + "." + a.old_key;
    const std::string new_name = std::string(a.section) + "." + a.key;
    toml::node* sec_node = root.get(a.section);
    if (sec_node != nullptr && !sec_node->is_table()) {
      return c.fail(a.section, std::string("expected a table [") + a.section + "]");
    }
    if (sec_node == nullptr) {
      root.insert(a.section, toml::table{});
      sec_node = root.get(a.section);
    }
    toml::table& sec = *sec_node->as_table();
    if (const toml::node* given = sec.get(a.key)) {
      if (!same_scalar(*given, *old_node)) {
        return c.fail(old_name, "is the deprecated name of " + new_name +
                                    " and disagrees with it (give one of them)");
      }
    } else {
      old_node->visit([&](const auto& v) { sec.insert(a.key, v); });
    }
    old_sec->erase(a.old_key);
    warnings.push_back(c.file + ": warning: " + old_name + " is deprecated, read as " + new_name);
  }
  return true;
}

bool load_table(toml::table& root, const std::string& file, Params& out, std::string& error,
                std::vector<std::string>& warnings) {
  Ctx c{file, error};
  // The warnings stand even when the file is then refused: an error about a
  // key the file spelt by its old name is read with the warning before it.
  const bool migrated = migrate_deprecated(c, root, warnings);
  if (!migrated) {
    return false;
  }
  if (!check_unknown(c, root)) {
    return false;
  }
  Params p = schema_defaults();
  // vehicle.name: required, non-empty string, at most 31 characters.
  const toml::node* name = lookup(root, "vehicle", "name");
  if (name == nullptr) {
    return c.fail("vehicle.name", "missing required key");
  }
  if (!name->is_string()) {
    return c.fail("vehicle.name", std::string("expected a string, got ") + type_name(*name));
  }
  const std::string& nm = name->as_string()->get();
  if (nm.empty() || nm.size() >= sizeof(p.name)) {
    return c.fail("vehicle.name", "must be 1 to " + std::to_string(sizeof(p.name) - 1) +
                                      " characters");
  }
  std::memset(p.name, 0, sizeof(p.name));
  std::memcpy(p.name, nm.data(), nm.size());

#define BETAMU_READ_F(s, key, m, req, def, lo, lox, hi, hix, unit, doc) \
  if (!read_float(c, root, #s, #key, req, p.m, lo, lox, hi, hix)) return false;
#define BETAMU_READ_U(s, key, m, req, def, lo, hi, unit, doc) \
  if (!read_uint(c, root, #s, #key, req, p.m, lo, hi)) return false;
#define BETAMU_READ_B(s, key, m, req, def, doc) \
  if (!read_bool(c, root, #s, #key, req, p.m)) return false;
#define BETAMU_READ_E(s, key, m, def, names, doc) \
  if (!read_enum(c, root, #s, #key, p.m, names)) return false;
  // An axle input key: absent leaves AsMotorCurrents (its fallback decides).
#define BETAMU_READ_A(s, key, m, fallback, doc)                                      \
  if (lookup(root, #s, #key) != nullptr) {                                           \
    bool sent = false;                                                               \
    if (!read_bool(c, root, #s, #key, false, sent)) return false;                    \
    p.m = sent ? ::betamu::AxleInput::Sent : ::betamu::AxleInput::NotSent;          \
  }
  BETAMU_FLOAT_PARAMS(BETAMU_READ_F)
  BETAMU_UINT_PARAMS(BETAMU_READ_U)
  BETAMU_BOOL_PARAMS(BETAMU_READ_B)
  BETAMU_ENUM_PARAMS(BETAMU_READ_E)
  BETAMU_AXLE_PARAMS(BETAMU_READ_A)
#undef BETAMU_READ_F
#undef BETAMU_READ_U
#undef BETAMU_READ_B
#undef BETAMU_READ_E
#undef BETAMU_READ_A

  // Rules across keys.
  if (!p.inputs.ground_speed && !p.inputs.wheel_speeds) {
    return c.fail("inputs.wheel_speeds",
                  "a vehicle without GROUND_SPEED (inputs.ground_speed = false) must have wheel "
                  "speeds");
  }
  out = p;
  return true;
}

/// Checks the raw text before toml++ sees it: it must be valid UTF-8 (no
/// overlong form, no surrogate, nothing above U+10FFFF, no truncated
/// sequence), hold no NUL byte, and have non-ASCII characters only where TOML
/// 1.0 allows them at all: in comments and strings (quoted keys included);
/// and a table header's '[' or '[[' must be followed (after blanks) by a key,
/// a quote or ']'. Debian's toml++ 3.3.0 has internal faults on text that
/// breaks these rules (and on a '}' inside an array and on a date followed by
/// a one-digit time, "1979-05-27 1 ", which this refuses too):
/// TOML_ASSERT_ASSUME in its key parser on "[" followed by
/// anything else ("[\0", "[$", "[\n": an assertion, and in the shipped
/// release library an assumption the compiler may exploit), undefined
/// behaviour (an unreachable switch default) in its Unicode whitespace test on
/// a non-ASCII character outside a string, such as U+038A in "\xCE\x8A".
/// With the shipped library they end in a parse error today, but nothing
/// guarantees it. The only valid TOML this refuses is a non-ASCII character
/// right after a line-ending backslash in a basic string (toml++ runs the same
/// whitespace test there); a vehicle file has no use for one. On failure error is
/// "FILE:LINE: reason at byte offset N (0xHH)", N counted from 0.
bool check_text(const std::string& text, const std::string& file, std::string& error) {
  enum class In { Toml, Comment, Basic, MlBasic, Literal, MlLiteral };
  In in = In::Toml;
  bool escape = false;     // in a basic string: after a backslash, before its escape character
  bool escape_ws = false;  // ... and white space after the backslash
  // Outside strings: whether a key's value is being read (after '=', until the
  // end of its line at bracket depth 0), its '[' and '{' depth, and whether
  // only blanks precede on this line (a '[' there outside a value starts a
  // table header).
  bool in_value = false;
  std::size_t depth = 0;
  bool line_start = true;
  bool after_sep = true;  // the previous character outside strings is a separator (below)
  bool bare = false;      // in a value: inside a bare token (below)
  std::size_t bare_start = 0;  // where it began
  std::uint64_t inline_tables = 0;  // bit d: the bracket at depth d is '{'
  std::size_t line = 1;
  const std::size_t n = text.size();
  const auto byte = [&text, n](std::size_t k) -> unsigned {
    return k < n ? static_cast<unsigned char>(text[k]) : 0x100u;  // 0x100: past the end
  };
  const auto fail = [&](std::size_t at, const std::string& reason) {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02X", byte(at) & 0xFFu);
    error = file + ":" + std::to_string(line) + ": " + reason + " at byte offset " + std::to_string(at) +
            " (" + hex + ")";
    return false;
  };
  // A run of quote characters q at k: its length.
  const auto run = [&](std::size_t k, char q) {
    std::size_t m = 0;
    while (k + m < n && text[k + m] == q) ++m;
    return m;
  };
  std::size_t i = 0;
  // Opens the string that the quote q at i starts; moves i past its delimiter.
  const auto open_string = [&](char q) {
    const bool ml = run(i, q) >= 3;
    in = q == '"' ? (ml ? In::MlBasic : In::Basic) : (ml ? In::MlLiteral : In::Literal);
    i += ml ? 3 : 1;
    after_sep = false;
  };
  if (n >= 3 && byte(0) == 0xEFu && byte(1) == 0xBBu && byte(2) == 0xBFu) i = 3;  // UTF-8 BOM
  while (i < n) {
    const unsigned b = byte(i);
    if (b == 0u) return fail(i, "NUL byte");
    if (b >= 0x80u) {
      // Sequence length and the range of its second byte (RFC 3629 table).
      std::size_t len = 0;
      unsigned lo = 0x80u, hi = 0xBFu;
      if (b >= 0xC2u && b <= 0xDFu) {
        len = 2;
      } else if (b >= 0xE0u && b <= 0xEFu) {
        len = 3;
        if (b == 0xE0u) lo = 0xA0u;  // overlong below U+0800
        if (b == 0xEDu) hi = 0x9Fu;  // U+D800..U+DFFF: surrogates
      } else if (b >= 0xF0u && b <= 0xF4u) {
        len = 4;
        if (b == 0xF0u) lo = 0x90u;  // overlong below U+10000
        if (b == 0xF4u) hi = 0x8Fu;  // above U+10FFFF
      } else {
        return fail(i, "invalid UTF-8");  // continuation byte, C0/C1 (overlong) or F5..FF
      }
      for (std::size_t k = 1; k < len; ++k) {
        const unsigned c = byte(i + k);
        const bool ok = k == 1 ? (c >= lo && c <= hi) : (c >= 0x80u && c <= 0xBFu);
        if (!ok) return fail(i, c == 0x100u ? "truncated UTF-8 sequence" : "invalid UTF-8");
      }
      if (in == In::Toml || escape) {
        return fail(i, in == In::Toml ? "non-ASCII character outside a string or comment"
                                      : "non-ASCII character after a backslash");
      }
      i += len;
      continue;
    }
    const char c = static_cast<char>(b);
    if (c == '\n') ++line;
    switch (in) {
      case In::Toml: {
        if (c == '\n') {
          if (depth == 0) in_value = false;
          line_start = true;
          after_sep = true;
          bare = false;
          break;
        }
        if (line_start && !in_value && c == '[') {
          std::size_t k = i + 1;
          if (k < n && text[k] == '[') ++k;
          while (k < n && (text[k] == ' ' || text[k] == '\t')) ++k;
          const unsigned d = byte(k);
          const bool key_start = (d >= 'A' && d <= 'Z') || (d >= 'a' && d <= 'z') ||
                                 (d >= '0' && d <= '9') || d == '_' || d == '-' || d == '"' ||
                                 d == '\'' || d == ']' || d == 0x100u || d == 0u;  // NUL: below
          if (!key_start) return fail(k, "expected a table name after '['");
        }
        if (c != ' ' && c != '\t' && c != '\r') line_start = false;
        // A quote opens a string only where TOML allows one: after a
        // separator. Inside a value toml++ reads a bare token (a number, a
        // date, a boolean) up to a blank, ',', ']', '}' or '#' before it
        // judges it, and runs its whitespace test on every character of it:
        // a quote in such a token ("0\"", "1.5e3'", "0a\"\"={\"") is no string.
        // Separators: blanks, '=', ',', an opening '[' or '{' after one, and
        // outside values (keys, headers) a '.' of a dotted key. In a value a
        // '.' belongs to a bare token, so a quoted key with a non-ASCII
        // character after a dot inside an inline table is refused too.
        const bool blank = c == ' ' || c == '\t' || c == '\r';
        if (c == '#') {
          bare = false;
          in = In::Comment;
          break;
        }
        if (!in_value) {
          if (c == '=') {
            in_value = true;
            depth = 0;
            after_sep = true;
          } else if ((c == '"' || c == '\'') && after_sep) {
            open_string(c);
            continue;
          } else {
            after_sep = blank || c == '.' || (c == '[' && after_sep);
          }
          break;
        }
        if (bare) {
          const bool inline_key_end =
              c == '=' && depth > 0 && ((inline_tables >> (depth - 1)) & 1u) != 0u;
          if (!(blank || c == ',' || c == ']' || c == '}' || inline_key_end)) break;
          bare = false;  // the terminator is read below
          // toml++ reads a 10-character token with '-' at 4 and 7 and a space
          // after it as a date whose time follows; one digit and then a
          // terminator meet TOML_ASSERT_ASSUME(!is_value_terminator) in its
          // scanner ("a = 1979-05-27 1 "). Never TOML: a time has HH:MM.
          // toml++ counts the token's characters without its '_' separators.
          char date[10] = {};
          std::size_t len = 0;
          for (std::size_t k = bare_start; k < i && len <= 10; ++k) {
            if (text[k] != '_') {
              if (len < 10) date[len] = text[k];
              ++len;
            }
          }
          // Refused whenever the digit after the space is not followed by
          // another (a terminator there is the fault: blanks, \n \v \f \r, ',',
          // ']', '}', '#'; anything else is no time either).
          const bool digit1 = i + 1 < n && text[i + 1] >= '0' && text[i + 1] <= '9';
          const bool digit2 = i + 2 < n && text[i + 2] >= '0' && text[i + 2] <= '9';
          if (c == ' ' && len == 10 && date[4] == '-' && date[7] == '-' && digit1 && !digit2) {
            return fail(i + 1, "a date followed by a one-digit time");
          }
        }
        if (blank || c == ',' || c == '=') {
          after_sep = true;
        } else if (c == '[' || c == '{') {
          if (depth >= 64) return fail(i, "arrays or inline tables nested more than 64 deep");
          const std::uint64_t bit = std::uint64_t{1} << depth;
          inline_tables = c == '{' ? (inline_tables | bit) : (inline_tables & ~bit);
          ++depth;
        } else if (c == ']' || c == '}') {
          // A '}' inside an array (or ']' inside an inline table) is never
          // TOML; at an element's place toml++ 3.3.0 meets it with
          // TOML_ASSERT_ASSUME(!is_value_terminator) ("a = [}").
          if (depth > 0 && (((inline_tables >> (depth - 1)) & 1u) != 0u) != (c == '}')) {
            return fail(i, c == '}' ? "'}' inside an array" : "']' inside an inline table");
          }
          if (depth > 0) --depth;
          after_sep = false;
        } else if ((c == '"' || c == '\'') && after_sep) {
          open_string(c);
          continue;
        } else {
          bare = true;  // also a quote after no separator
          bare_start = i;
          after_sep = false;
        }
        break;
      }
      case In::Comment:
        if (c == '\n') {
          in = In::Toml;
          after_sep = true;
          if (depth == 0) in_value = false;
          line_start = true;
        }
        break;
      case In::Basic:
      case In::MlBasic:
        if (escape) {
          // A backslash escapes the one character after it; followed by white
          // space it is a line-ending backslash: toml++ skips the white space
          // (newlines included) and reads on from the first other character.
          const bool ws = c == ' ' || c == '\t' || c == '\r' || c == '\n';
          if (in == In::Basic && c == '\n') {
            in = In::Toml;  // toml++ reports the error
            escape = false;
            escape_ws = false;
            break;
          }
          if (ws) {
            escape_ws = true;
            break;
          }
          escape = false;
          if (!escape_ws) break;  // the escaped character itself
          escape_ws = false;      // after a line-ending backslash: an ordinary character
        }
        if (c == '\\') {
          escape = true;
        } else if (in == In::Basic && (c == '"' || c == '\n')) {
          in = In::Toml;  // a newline ends it too: toml++ reports the error
        } else if (in == In::MlBasic && c == '"') {
          // Up to two quotes before the closing three belong to the string.
          const std::size_t m = run(i, '"');
          if (m >= 3) in = In::Toml;
          i += m >= 3 ? (m > 5 ? 5 : m) : m;
          continue;
        }
        break;
      case In::Literal:
        if (c == '\'' || c == '\n') in = In::Toml;
        break;
      case In::MlLiteral:
        if (c == '\'') {
          const std::size_t m = run(i, '\'');
          if (m >= 3) in = In::Toml;
          i += m >= 3 ? (m > 5 ? 5 : m) : m;
          continue;
        }
        break;
    }
    ++i;
  }
  return true;
}

}  // namespace

const char* default_vehicle_path() {
  // Computed once (data_dir() reads the environment and /proc/self/exe), into
  // static storage rather than a static std::string: no allocation outlives
  // the call (the tests' leak detector). 4096: PATH_MAX on Linux.
  static char path[4096];
  static const bool done = [] {
    const std::string p = data_dir() + "/vehicles/compact-4wm-ev.toml";
    std::snprintf(path, sizeof path, "%s", p.c_str());
    return true;
  }();
  (void)done;
  return path;
}

bool load_vehicle_string(const std::string& text, const std::string& file, Params& out,
                         std::string& error, std::vector<std::string>* warnings) {
  if (!check_text(text, file, error)) {
    return false;
  }
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    error = file + ":" + std::to_string(e.source().begin.line) + ": " +
            std::string(e.description());
    return false;
  }
  std::vector<std::string> found;
  const bool ok = load_table(root, file, out, error, found);
  if (warnings != nullptr) {
    warnings->insert(warnings->end(), found.begin(), found.end());
  } else {
    for (const std::string& w : found) std::fprintf(stderr, "%s\n", w.c_str());
  }
  return ok;
}

bool load_vehicle_file(const std::string& path, Params& out, std::string& error,
                       std::vector<std::string>* warnings) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot open file: " + std::strerror(errno);
    return false;
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) {
    error = path + ": read error";
    return false;
  }
  return load_vehicle_string(buf.str(), path, out, error, warnings);
}


}  // namespace betamu::config
