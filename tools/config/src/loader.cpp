#include "betamu/config/loader.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>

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
  BETAMU_FLOAT_PARAMS(BETAMU_KEY_F)
  BETAMU_UINT_PARAMS(BETAMU_KEY_U)
  BETAMU_BOOL_PARAMS(BETAMU_KEY_B)
  BETAMU_ENUM_PARAMS(BETAMU_KEY_E)
#undef BETAMU_KEY_F
#undef BETAMU_KEY_U
#undef BETAMU_KEY_B
#undef BETAMU_KEY_E
  return false;
}

bool check_unknown(Ctx& c, const toml::table& root) {
  for (const auto& [sk, sv] : root) {
    const std::string sec(sk.str());
    if (sec != "vehicle" && sec != "wheel" && sec != "tire" && sec != "inputs" &&
        sec != "observer") {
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

bool load_table(const toml::table& root, const std::string& file, Params& out, std::string& error) {
  Ctx c{file, error};
  if (!check_unknown(c, root)) {
    return false;
  }
  Params p = default_params();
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
  BETAMU_FLOAT_PARAMS(BETAMU_READ_F)
  BETAMU_UINT_PARAMS(BETAMU_READ_U)
  BETAMU_BOOL_PARAMS(BETAMU_READ_B)
  BETAMU_ENUM_PARAMS(BETAMU_READ_E)
#undef BETAMU_READ_F
#undef BETAMU_READ_U
#undef BETAMU_READ_B
#undef BETAMU_READ_E

  // Rules across keys.
  if (!p.inputs.ground_speed && !p.inputs.wheel_speeds) {
    return c.fail("inputs.wheel_speeds",
                  "a vehicle without GROUND_SPEED (inputs.ground_speed = false) must have wheel "
                  "speeds");
  }
  out = p;
  return true;
}

}  // namespace

const char* default_vehicle_path() { return BETAMU_DEFAULT_VEHICLE; }

bool load_vehicle_string(const std::string& text, const std::string& file, Params& out,
                         std::string& error) {
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    error = file + ":" + std::to_string(e.source().begin.line) + ": " +
            std::string(e.description());
    return false;
  }
  return load_table(root, file, out, error);
}

bool load_vehicle_file(const std::string& path, Params& out, std::string& error) {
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
  return load_vehicle_string(buf.str(), path, out, error);
}


}  // namespace betamu::config
