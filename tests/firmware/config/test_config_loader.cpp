// Tests of firmware/config: the vehicle-file loader on the shipped file and on one
// broken file per rule of docs/vehicle-file.md, and the ECU
// build's generated constant data against the loader.
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "betamu/build_params.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params_hash.hpp"
#include "betamu/config/loader.hpp"

#include <CppUTest/TestHarness.h>

namespace {

std::string shipped_path() {
  return std::string(BETAMU_SOURCE_DIR) + "/config/vehicles/compact-4wm-ev.toml";
}

std::string shipped_text() {
  std::ifstream in(shipped_path());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The shipped file with the first line starting with `prefix` replaced by
/// `replacement` (empty: the line is removed). Fails the test when absent.
std::string edit(const std::string& prefix, const std::string& replacement) {
  std::istringstream in(shipped_text());
  std::string line, out;
  bool found = false;
  while (std::getline(in, line)) {
    if (!found && line.rfind(prefix, 0) == 0) {
      found = true;
      if (!replacement.empty()) out += replacement + "\n";
      continue;
    }
    out += line + "\n";
  }
  CHECK_TEXT(found, prefix.c_str());
  return out;
}

/// Loads text and expects failure with a message "bad.toml: <key>: ..." that
/// contains `reason`.
void expect_refused(const std::string& text, const std::string& key, const std::string& reason) {
  betamu::Params p = betamu::default_params();
  p.vehicle.mass_kg = 1.0f;  // sentinel: must stay untouched
  std::string error;
  CHECK_FALSE(betamu::config::load_vehicle_string(text, "bad.toml", p, error));
  const std::string head = "bad.toml: " + key + ": ";
  CHECK_TEXT(error.rfind(head, 0) == 0, error.c_str());
  CHECK_TEXT(error.find(reason) != std::string::npos, error.c_str());
  DOUBLES_EQUAL(1.0, p.vehicle.mass_kg, 0.0);
}

bool same_params(const betamu::Params& a, const betamu::Params& b) {
  if (std::strcmp(a.name, b.name) != 0) return false;
#define CMP_F(s, k, m, req, def, lo, lox, hi, hix, unit, doc) if (a.m != b.m) return false;
#define CMP_U(s, k, m, req, def, lo, hi, unit, doc) if (a.m != b.m) return false;
#define CMP_B(s, k, m, req, def, doc) if (a.m != b.m) return false;
#define CMP_E(s, k, m, def, names, doc) if (a.m != b.m) return false;
  BETAMU_FLOAT_PARAMS(CMP_F)
  BETAMU_UINT_PARAMS(CMP_U)
  BETAMU_BOOL_PARAMS(CMP_B)
  BETAMU_ENUM_PARAMS(CMP_E)
#undef CMP_F
#undef CMP_U
#undef CMP_B
#undef CMP_E
  return true;
}

}  // namespace

TEST_GROUP(config_loader){};

TEST(config_loader, shipped_file_is_the_default_vehicle) {
  betamu::Params p{};
  std::string error;
  CHECK_TEXT(betamu::config::load_vehicle_file(shipped_path(), p, error), error.c_str());
  CHECK_TRUE(same_params(betamu::default_params(), p));
  // Found relative to the program (data_dir.hpp): this test runs in BUILD/tests,
  // whose ../share/betamu/vehicles is a link to the source's config/vehicles.
  const std::string expected = std::string(BETAMU_BINARY_DIR) + "/share/betamu/vehicles/compact-4wm-ev.toml";
  STRCMP_EQUAL(expected.c_str(), betamu::config::default_vehicle_path());
  CHECK_TRUE(std::filesystem::equivalent(shipped_path(), betamu::config::default_vehicle_path()));
}

TEST(config_loader, generated_constant_data_equals_the_loaded_file) {
  // build_params.hpp was generated at build time from the same file.
  betamu::Params p{};
  std::string error;
  CHECK_TEXT(betamu::config::load_vehicle_file(shipped_path(), p, error), error.c_str());
  CHECK_TRUE(same_params(betamu::kBuildParams, p));
  CHECK(betamu::config_hash(p) == betamu::kBuildConfigHash);
}

TEST(config_loader, the_default_vehicle_is_its_file_only) {
  // default_vehicle.hpp is generated from the shipped file; the schema holds
  // no vehicle: every required key of schema_defaults() is 0 and the name
  // empty, so the default vehicle's numbers exist in its file only.
  betamu::Params p{};
  std::string error;
  CHECK_TEXT(betamu::config::load_vehicle_file(shipped_path(), p, error), error.c_str());
  CHECK_TRUE(same_params(betamu::kDefaultVehicle, p));
  CHECK(betamu::config_hash(p) == betamu::kDefaultVehicleConfigHash);
  const betamu::Params s = betamu::schema_defaults();
  STRCMP_EQUAL("", s.name);
  int required = 0;
#define REQUIRED_IS_ZERO(sec, key, m, req, def, lo, lox, hi, hix, unit, doc) \
  if (req) {                                                                \
    ++required;                                                             \
    CHECK_EQUAL_TEXT(0.0f, s.m, #sec "." #key);                              \
    CHECK_TEXT(p.m > 0.0f, #sec "." #key);                                   \
  }
  BETAMU_FLOAT_PARAMS(REQUIRED_IS_ZERO)
#undef REQUIRED_IS_ZERO
  CHECK_EQUAL(14, required);  // docs/vehicle-file.md: every required key but vehicle.name
  // A file with only the required keys means the schema's defaults elsewhere.
  CHECK_EQUAL(s.observer.period_ms, p.observer.period_ms);
}

TEST(config_loader, hash_changes_with_any_value) {
  betamu::Params a = betamu::default_params();
  betamu::Params b = a;
  b.observer.pole1_per_s = -10.5f;
  CHECK(betamu::config_hash(a) != betamu::config_hash(b));
}

TEST(config_loader, integers_accepted_for_floats_and_optional_keys_read) {
  betamu::Params p{};
  std::string error;
  std::string text = edit("mass =", "mass = 1500");
  text = text.substr(0, text.find("[speed]"));  // ends in [observer]
  text += "pole1 = -7.5\nmodel = \"linear\"\ngain = \"decoupled\"\nperiod_ms = 5\n";
  CHECK_TEXT(betamu::config::load_vehicle_string(text, "ok.toml", p, error), error.c_str());
  DOUBLES_EQUAL(1500.0, p.vehicle.mass_kg, 0.0);
  DOUBLES_EQUAL(-7.5, p.observer.pole1_per_s, 0.0);
  CHECK(p.observer.model == betamu::ObserverModel::Linear);
  CHECK(p.observer.gain == betamu::GainStructure::Decoupled);
  UNSIGNED_LONGS_EQUAL(5000u, betamu::period_us(p));
}

TEST(config_loader, optional_keys_take_their_defaults) {
  // Only the required keys.
  const std::string text =
      "[vehicle]\nname = \"min\"\nmass = 1400.0\nyaw_inertia = 1900.0\ncg_to_front_axle = 1.05\n"
      "cg_to_rear_axle = 1.25\ntrack_front = 1.40\ntrack_rear = 1.38\ncg_height = 0.55\n"
      "steering_ratio = 15.0\n[wheel]\nradius = 0.28\ninertia = 1.0\nmotor_torque_constant = 2.0\n"
      "[tire]\ncornering_stiffness_front = 35000.0\ncornering_stiffness_rear = 42000.0\n"
      "mu_default = 0.9\n";
  betamu::Params p{};
  std::string error;
  CHECK_TEXT(betamu::config::load_vehicle_string(text, "min.toml", p, error), error.c_str());
  STRCMP_EQUAL("min", p.name);
  DOUBLES_EQUAL(20.0, p.tire.longitudinal_stiffness, 0.0);
  CHECK_FALSE(p.inputs.ground_speed);
  CHECK_TRUE(p.inputs.wheel_speeds);
  DOUBLES_EQUAL(3.0, p.observer.min_speed_mps, 0.0);
  DOUBLES_EQUAL(30.0, p.observer.mu_hold_s, 0.0);
}

TEST(config_loader, unknown_key_refused) {
  expect_refused(edit("mass =", "mass = 1400.0\nmasss = 1.0"), "vehicle.masss", "unknown key");
}

TEST(config_loader, unknown_section_refused) {
  expect_refused(shipped_text() + "[engine]\npower = 1.0\n", "engine", "unknown section");
}

TEST(config_loader, missing_required_key_refused) {
  expect_refused(edit("yaw_inertia =", ""), "vehicle.yaw_inertia", "missing required key");
  expect_refused(edit("name =", ""), "vehicle.name", "missing required key");
  expect_refused(edit("mu_default =", ""), "tire.mu_default", "missing required key");
}

TEST(config_loader, wrong_type_refused) {
  expect_refused(edit("mass =", "mass = \"heavy\""), "vehicle.mass", "expected a number");
  expect_refused(edit("name =", "name = 7"), "vehicle.name", "expected a string");
  expect_refused(edit("ground_speed =", "ground_speed = 1"), "inputs.ground_speed",
                 "expected a boolean");
  expect_refused(edit("[observer]", "[observer]\nperiod_ms = 10.0"), "observer.period_ms",
                 "expected an integer");
  expect_refused(edit("[observer]", "[observer]\nmodel = \"quadratic\""), "observer.model", "unknown value");
  // A section given as a value.
  std::string no_observer = shipped_text();
  no_observer = no_observer.substr(0, no_observer.find("[observer]"));
  expect_refused("observer = 3\n" + no_observer, "observer", "expected a table");
}

TEST(config_loader, nan_and_infinity_refused) {
  expect_refused(edit("mass =", "mass = nan"), "vehicle.mass", "NaN");
  expect_refused(edit("cg_height =", "cg_height = inf"), "vehicle.cg_height", "finite");
}

TEST(config_loader, out_of_physical_range_refused) {
  expect_refused(edit("mass =", "mass = 0.0"), "vehicle.mass", "out of range");
  expect_refused(edit("mass =", "mass = -1400.0"), "vehicle.mass", "out of range");
  expect_refused(edit("yaw_inertia =", "yaw_inertia = -1.0"), "vehicle.yaw_inertia",
                 "out of range");
  expect_refused(edit("cg_to_front_axle =", "cg_to_front_axle = 5.0"),
                 "vehicle.cg_to_front_axle", "out of range");
  expect_refused(edit("steering_ratio =", "steering_ratio = 0.5"), "vehicle.steering_ratio",
                 "out of range");
  expect_refused(edit("steering_ratio =", "steering_ratio = 40.5"), "vehicle.steering_ratio",
                 "out of range");
  expect_refused(edit("mu_default =", "mu_default = 2.5"), "tire.mu_default", "out of range");
  expect_refused(edit("mu_default =", "mu_default = 0.04"), "tire.mu_default", "out of range");
  expect_refused(edit("motor_torque_constant =", "motor_torque_constant = 0"),
                 "wheel.motor_torque_constant", "out of range");
  expect_refused(edit("min_speed =", "min_speed = 5.5"), "observer.min_speed", "out of range");
  expect_refused(edit("[observer]", "[observer]\npole1 = 3.0"), "observer.pole1", "out of range");
}

TEST(config_loader, bounds_hold_for_the_stored_float) {
  // 1e-50 > 0 in double, but it is stored as 0.0f: refused (found by
  // fuzz_config; corpus file mass-underflow.toml). 1e39 overflows float.
  expect_refused(edit("mass =", "mass = 1e-50"), "vehicle.mass", "out of range (0, 100000]");
  expect_refused(edit("mass =", "mass = 1e39"), "vehicle.mass", "out of range (0, 100000]");
  expect_refused(edit("yaw_inertia =", "yaw_inertia = -1e-46"), "vehicle.yaw_inertia", "out of range");
}

TEST(config_loader, range_limits_are_inclusive) {
  betamu::Params p{};
  std::string error;
  CHECK_TEXT(betamu::config::load_vehicle_string(edit("mu_default =", "mu_default = 2.0"), "a",
                                                 p, error),
             error.c_str());
  CHECK_TEXT(betamu::config::load_vehicle_string(edit("steering_ratio =", "steering_ratio = 1"),
                                                 "b", p, error),
             error.c_str());
  CHECK_TEXT(betamu::config::load_vehicle_string(edit("min_speed =", "min_speed = 5.0"), "c", p,
                                                 error),
             error.c_str());
}

TEST(config_loader, vehicle_without_ground_speed_needs_wheel_speeds) {
  expect_refused(edit("wheel_speeds =", "wheel_speeds = false"), "inputs.wheel_speeds",
                 "must have wheel speeds");
  betamu::Params p{};
  std::string error;
  std::string text = edit("wheel_speeds =", "wheel_speeds = false");
  text = text.replace(text.find("ground_speed = false"), 20, "ground_speed = true");
  CHECK_TEXT(betamu::config::load_vehicle_string(text, "gs.toml", p, error), error.c_str());
}

TEST(config_loader, syntax_error_names_file_and_line) {
  betamu::Params p{};
  std::string error;
  CHECK_FALSE(betamu::config::load_vehicle_string("[vehicle]\nname = \"x\"\nmass = = 3\n",
                                                  "syn.toml", p, error));
  CHECK_TEXT(error.rfind("syn.toml:3: ", 0) == 0, error.c_str());
}

TEST(config_loader, missing_file_names_the_file) {
  betamu::Params p{};
  std::string error;
  CHECK_FALSE(betamu::config::load_vehicle_file("/nonexistent/v.toml", p, error));
  CHECK_TEXT(error.rfind("/nonexistent/v.toml: cannot open file", 0) == 0, error.c_str());
}

// ---------------------------------------------------------------------------
// Every documented bound of the schema (firmware/params/include/betamu/params.hpp),
// generated from the schema's X-macro rather than listed by hand: the bound
// value as written there is accepted when the bound is inclusive and refused
// when it is exclusive; the next float beyond it and a value a relative 1e-6
// beyond it are refused; the next float inside an exclusive bound is accepted.
// ---------------------------------------------------------------------------
namespace {

/// A float as the shortest decimal that reads back as the same float (9
/// significant digits always round-trip a float).
std::string float_text(float f) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
  std::string s(buf);
  // TOML: a float needs a '.', an exponent or is an integer; all are valid.
  return s;
}

/// A double with every digit (17 significant digits round-trip a double).
std::string double_text(double d) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.17g", d);
  return std::string(buf);
}

/// The bound as written in the schema (a float literal: "0.05f" -> "0.05").
std::string literal_text(const char* lit) {
  std::string s(lit);
  if (!s.empty() && (s.back() == 'f' || s.back() == 'F')) s.pop_back();
  if (!s.empty() && (s.back() == 'u' || s.back() == 'U')) s.pop_back();
  return s;
}

/// A complete vehicle file from the schema's defaults, with section.key set
/// to `value` (TOML text).
std::string schema_document(const std::string& section, const std::string& key,
                            const std::string& value) {
  const betamu::Params d = betamu::default_params();
  const char* const sections[] = {"vehicle", "wheel", "tire", "inputs", "observer", "mu", "speed", "offsets"};
  std::string doc;
  bool found = false;
  for (const char* sec : sections) {
    doc += std::string("[") + sec + "]\n";
    if (std::string(sec) == "vehicle") doc += "name = \"bounds\"\n";
    auto line = [&](const char* s, const char* k, const std::string& def) {
      if (std::string(s) != sec) return;
      const bool target = section == s && key == k;
      found = found || target;
      doc += std::string(k) + " = " + (target ? value : def) + "\n";
    };
#define DOC_F(s, k, m, req, def, lo, lox, hi, hix, unit, doc) line(#s, #k, float_text(d.m));
#define DOC_U(s, k, m, req, def, lo, hi, unit, doc) line(#s, #k, std::to_string(d.m));
#define DOC_B(s, k, m, req, def, doc) line(#s, #k, d.m ? "true" : "false");
#define DOC_E(s, k, m, def, names, doc) \
  line(#s, #k, std::string("\"") + names[static_cast<int>(d.m)] + "\"");
    BETAMU_FLOAT_PARAMS(DOC_F)
    BETAMU_UINT_PARAMS(DOC_U)
    BETAMU_BOOL_PARAMS(DOC_B)
    BETAMU_ENUM_PARAMS(DOC_E)
#undef DOC_F
#undef DOC_U
#undef DOC_B
#undef DOC_E
  }
  CHECK_TEXT(found, (section + "." + key).c_str());
  return doc;
}

/// Loads the schema document with section.key = value; true when accepted.
bool loads(const std::string& section, const std::string& key, const std::string& value,
           std::string& error) {
  betamu::Params p{};
  return betamu::config::load_vehicle_string(schema_document(section, key, value), "bounds.toml",
                                             p, error);
}

struct BoundCase {
  std::string name;
  std::string text;
  bool want_accepted;
};

void check_bound_cases(const std::string& section, const std::string& key,
                       const std::vector<BoundCase>& cases, int& checked) {
  for (const BoundCase& c : cases) {
    std::string error;
    const bool ok = loads(section, key, c.text, error);
    const std::string what = section + "." + key + " = " + c.text + " (" + c.name + "): " +
                             (ok ? "accepted" : "refused: " + error);
    CHECK_TEXT(ok == c.want_accepted, what.c_str());
    if (!c.want_accepted) {
      CHECK_TEXT(error.find("out of range") != std::string::npos, what.c_str());
    }
    ++checked;
  }
}

/// The cases of one float bound: `bound` (the schema's float), `literal` (as
/// written), `outward` (+1: the upper bound, beyond is larger; -1: the lower).
std::vector<BoundCase> float_bound_cases(float bound, const char* literal, bool exclusive,
                                         int outward) {
  const float inf = std::numeric_limits<float>::infinity();
  const float beyond = std::nextafter(bound, outward > 0 ? inf : -inf);
  const float inside = std::nextafter(bound, outward > 0 ? -inf : inf);
  std::vector<BoundCase> v;
  v.push_back({"the bound as documented", literal_text(literal), !exclusive});
  v.push_back({"the bound's float", float_text(bound), !exclusive});
  v.push_back({"the next float beyond", float_text(beyond), false});
  v.push_back({"the next float inside", float_text(inside), true});
  const double b = static_cast<double>(bound);
  if (b != 0.0) {
    v.push_back({"a relative 1e-6 beyond", double_text(b + outward * 1.0e-6 * std::fabs(b)), false});
  } else {
    v.push_back({"1e-30 beyond", outward > 0 ? "1e-30" : "-1e-30", false});
  }
  return v;
}

}  // namespace

TEST(config_loader, every_documented_float_bound_of_the_schema) {
  int checked = 0;
  int keys = 0;
#define BOUNDS_F(s, k, m, req, def, lo, lox, hi, hix, unit, doc)                         \
  ++keys;                                                                                \
  check_bound_cases(#s, #k, float_bound_cases(lo, #lo, lox, -1), checked);              \
  check_bound_cases(#s, #k, float_bound_cases(hi, #hi, hix, +1), checked);
  BETAMU_FLOAT_PARAMS(BOUNDS_F)
#undef BOUNDS_F
  CHECK(keys >= 40);
  LONGS_EQUAL(keys * 10, checked);
}

TEST(config_loader, every_documented_integer_bound_of_the_schema) {
  int checked = 0;
#define BOUNDS_U(s, k, m, req, def, lo, hi, unit, doc)                                     \
  check_bound_cases(#s, #k,                                                                \
                    {{"the lower bound", literal_text(#lo), true},                         \
                     {"one below", std::to_string(static_cast<long long>(lo) - 1), false}, \
                     {"the upper bound", literal_text(#hi), true},                         \
                     {"one above", std::to_string(static_cast<long long>(hi) + 1), false}}, \
                    checked);
  BETAMU_UINT_PARAMS(BOUNDS_U)
#undef BOUNDS_U
  LONGS_EQUAL(8, checked);
}

// tire.law is the one tire law; observer.mu_id_curve (the former name of the
// longitudinal curve's choice) is a deprecated alias of it: read as tire.law
// with a warning, and beside it accepted only when they agree.
TEST(config_loader, mu_id_curve_is_a_deprecated_alias_of_tire_law) {
  betamu::Params p{};
  std::string error;
  std::vector<std::string> warnings;
  const std::string no_law = edit("law =", "");
  const std::string alias = edit("[observer]", "[observer]\nmu_id_curve = \"brush\"");
  CHECK_TEXT(betamu::config::load_vehicle_string(edit("law =", ""), "c", p, error, &warnings), error.c_str());
  CHECK(p.tire.law == betamu::TireLaw::Arctan);  // the default
  CHECK(warnings.empty());
  const std::string alias_no_law = no_law.substr(0, no_law.find("[observer]")) +
                                   "[observer]\nmu_id_curve = \"brush\"\n";
  CHECK_TEXT(betamu::config::load_vehicle_string(alias_no_law, "b", p, error, &warnings), error.c_str());
  CHECK(p.tire.law == betamu::TireLaw::Brush);
  LONGS_EQUAL(1, warnings.size());
  STRCMP_EQUAL("b: warning: observer.mu_id_curve is deprecated, read as tire.law", warnings[0].c_str());
  CHECK_TEXT(betamu::config::load_vehicle_string(edit("[observer]", "[observer]\nmu_id_curve = \"arctan\""), "d",
                                                 p, error, &warnings),
             error.c_str());
  CHECK(p.tire.law == betamu::TireLaw::Arctan);
  expect_refused(alias, "observer.mu_id_curve", "deprecated name of tire.law and disagrees with it");
}

// The raw text is checked before toml++ parses it (loader.cpp, check_text):
// valid UTF-8, no NUL, non-ASCII only in comments and strings.
namespace {

/// Loads bytes and expects "bad.toml:LINE: <reason> at byte offset <offset>".
void expect_text_refused(const std::string& bytes, int line, const std::string& reason,
                         std::size_t offset) {
  betamu::Params p = betamu::default_params();
  p.vehicle.mass_kg = 1.0f;  // sentinel: must stay untouched
  std::string error;
  CHECK_FALSE(betamu::config::load_vehicle_string(bytes, "bad.toml", p, error));
  const std::string want =
      "bad.toml:" + std::to_string(line) + ": " + reason + " at byte offset " + std::to_string(offset);
  CHECK_TEXT(error.rfind(want, 0) == 0, (error + " (expected " + want + ")").c_str());
  DOUBLES_EQUAL(1.0, p.vehicle.mass_kg, 0.0);
}

/// The shipped file with `extra` appended: must load.
void expect_text_accepted(const std::string& extra) {
  betamu::Params p{};
  std::string error;
  CHECK_TEXT(betamu::config::load_vehicle_string(shipped_text() + extra, "ok.toml", p, error),
             error.c_str());
}

}  // namespace

TEST(config_loader, toml_plus_plus_faults_refused_before_parsing) {
  // Debian's toml++ 3.3.0: an assertion (an assumption in the release
  // library) on a table header's "[" followed by anything but a key,
  // undefined behaviour in its Unicode whitespace test on U+038A outside a
  // string.
  expect_text_refused(std::string("\x5b\x00", 2), 1, "NUL byte", 1);
  expect_text_refused("[$", 1, "expected a table name after '['", 1);
  // TOML_ASSERT_ASSUME(!is_value_terminator) in its value parser (found by
  // fuzz_config; corpus file toml-fault-brace-in-array.toml).
  expect_text_refused("a = [}\n", 1, "'}' inside an array", 5);
  expect_text_refused("a = [1,\n # }\n}\n", 3, "'}' inside an array", 13);
  expect_text_refused("a = {b=[}]}\n", 1, "'}' inside an array", 8);
  expect_text_refused("a = {b=1]\n", 1, "']' inside an inline table", 8);
  // TOML_ASSERT_ASSUME(!is_value_terminator) in its value scanner after a
  // date and a space (found by fuzz_config; corpus file toml-fault-date-space.toml).
  expect_text_refused("a = 1979-05-27 1 \n", 1, "a date followed by a one-digit time", 15);
  expect_text_refused("a = [1979-05-27 1,\n", 1, "a date followed by a one-digit time", 16);
  expect_text_refused("a = 0950-n0-ea 1 ", 1, "a date followed by a one-digit time", 15);
  expect_text_refused("a = {b=1979-05-27 1}\n", 1, "a date followed by a one-digit time", 18);
  // ... counting the characters without '_' (corpus file toml-fault-date-space-underscores.toml).
  expect_text_refused("w=0__83=-n0-ea 1\n", 1, "a date followed by a one-digit time", 15);
  expect_text_refused("w=0__83=-n0-ea 1\v", 1, "a date followed by a one-digit time", 15);
  expect_text_refused("a = 1979-05-27 1", 1, "a date followed by a one-digit time", 15);
  expect_text_refused("[[$]]", 1, "expected a table name after '['", 2);
  expect_text_refused("[ \t%]", 1, "expected a table name after '['", 3);
  expect_text_refused("[\n", 1, "expected a table name after '['", 1);
  expect_text_refused("[vehicle]\n  [\x01\n", 2, "expected a table name after '['", 13);
  expect_text_refused("a = 1 # [\n[\x7f]\n", 2, "expected a table name after '['", 11);
  expect_text_refused("\xce\x8a", 1, "non-ASCII character outside a string or comment", 0);
  expect_text_refused("a = 1 \xce\x8a\n", 1, "non-ASCII character outside a string or comment", 6);
  expect_text_refused("[vehicle]\nname = \"x\"\xc2\xa0\n", 2,
                      "non-ASCII character outside a string or comment", 20);
  // After a line-ending backslash toml++ runs the same whitespace test.
  expect_text_refused("a = \"\"\"x\\\n   \xce\x8a\"\"\"\n", 2, "non-ASCII character after a backslash", 13);
  expect_text_refused("a = \"x\\ \xce\x8a\"\n", 1, "non-ASCII character after a backslash", 8);
  // After a line-ending backslash the next quote is no escaped quote: here it
  // closes the string, and the character after it is outside (found by
  // fuzz_config; corpus file lexer-line-ending-backslash.toml).
  expect_text_refused("a = \"\"\"x\\\n \"\"\"\n\xc3\xa9\"\n", 3,
                      "non-ASCII character outside a string or comment", 15);
  // A quote right after a bare value is part of that value's token for
  // toml++, which runs the whitespace test on what follows (found by
  // fuzz_config; corpus file lexer-quote-after-value.toml).
  expect_text_refused("a = 0\"\xc3\xa9\"\n", 1, "non-ASCII character outside a string or comment", 6);
  expect_text_refused("a = 1.5e3'\xc3\xa9'\n", 1, "non-ASCII character outside a string or comment", 10);
  expect_text_refused("a = [0\"\xc3\xa9\"]\n", 1, "non-ASCII character outside a string or comment", 7);
  expect_text_refused("a = 1.\"\xc3\xa9\"\n", 1, "non-ASCII character outside a string or comment", 7);
  expect_text_refused("a = 1['''\xce\xbc'''\n", 1, "non-ASCII character outside a string or comment", 9);
  expect_text_refused("a = [1{\"\xce\xbc\"\n", 1, "non-ASCII character outside a string or comment", 8);
  expect_text_refused("a =0a\"\"\"\"={\"+\xef\xb8\xbf\"\n", 1,
                      "non-ASCII character outside a string or comment", 13);
}

TEST(config_loader, brackets_inside_values_are_no_table_headers) {
  // A '[' that starts a line inside a multi-line array is an array, not a
  // header: the text check lets it through (the loader then names the key).
  const char* texts[] = {"[observer]\nx = [\n[]]\n", "[observer]\nx = [ # c [\n  [ ], [\n[1]]]\n",
                         "[observer]\nx = [\n\"[\", '[$'\n]\n", "[observer]\nx = { a = [\n[]] }\n",
                         "[observer]\nx = 1979-05-27 07:32:00\n", "[observer]\nx = [1979-05-27 07:32:00Z, 2]\n"};
  for (const char* t : texts) {
    betamu::Params p{};
    std::string error;
    CHECK_FALSE(betamu::config::load_vehicle_string(t, "ok.toml", p, error));
    CHECK_TEXT(error.find("unknown key") != std::string::npos || error.find("table name") == std::string::npos,
               error.c_str());
    CHECK_TEXT(error.find("byte offset") == std::string::npos, error.c_str());
  }
}

TEST(config_loader, invalid_utf8_refused) {
  expect_text_refused("# \x80\n", 1, "invalid UTF-8", 2);                // lone continuation byte
  expect_text_refused("# \xc0\xaf\n", 1, "invalid UTF-8", 2);            // overlong '/'
  expect_text_refused("# \xc1\xbf\n", 1, "invalid UTF-8", 2);            // overlong
  expect_text_refused("# \xe0\x80\xaf\n", 1, "invalid UTF-8", 2);        // overlong, 3 bytes
  expect_text_refused("# \xf0\x80\x80\xaf\n", 1, "invalid UTF-8", 2);    // overlong, 4 bytes
  expect_text_refused("a = \"\xed\xa0\x80\"\n", 1, "invalid UTF-8", 5);  // surrogate U+D800
  expect_text_refused("a = \"\xed\xbf\xbf\"\n", 1, "invalid UTF-8", 5);  // surrogate U+DFFF
  expect_text_refused("# \xf4\x90\x80\x80\n", 1, "invalid UTF-8", 2);    // U+110000
  expect_text_refused("# \xf5\x80\x80\x80\n", 1, "invalid UTF-8", 2);    // F5: never valid
  expect_text_refused("# \xff\n", 1, "invalid UTF-8", 2);
  expect_text_refused("# ok\n# \xe2\x82", 2, "truncated UTF-8 sequence", 7);  // at the end
  expect_text_refused("# \xe2\x82x\n", 1, "invalid UTF-8", 2);           // cut short by 'x'
  expect_text_refused(std::string("[vehicle]\nname = \"a\0b\"\n", 23), 2, "NUL byte", 19);
}

TEST(config_loader, valid_multibyte_utf8_accepted_in_comments_and_strings) {
  // Two-, three- and four-byte characters, the largest scalar values of each
  // length, in comments, basic and literal strings (one- and multi-line),
  // quoted keys are not vehicle keys, so strings go into vehicle.name here.
  expect_text_accepted("# \xc2\xb5 \xce\xb2 \xe2\x82\xac \xef\xbf\xbd \xf0\x9f\x9a\x97 \xf4\x8f\xbf\xbf\n");
  expect_text_accepted("#\xce\x8a\n");
  betamu::Params p{};
  std::string error;
  const std::string named = edit("name =", "name = \"\xc3\xa9v \xce\xbc\"");
  CHECK_TEXT(betamu::config::load_vehicle_string(named, "ok.toml", p, error), error.c_str());
  STRCMP_EQUAL("\xc3\xa9v \xce\xbc", p.name);
  const std::string literal = edit("name =", "name = '\xe2\x82\xac'  # \xce\x8a");
  CHECK_TEXT(betamu::config::load_vehicle_string(literal, "ok.toml", p, error), error.c_str());
  STRCMP_EQUAL("\xe2\x82\xac", p.name);
  const std::string ml = edit("name =", "name = \"\"\"\xce\x8a\"x\"\"\"\"");
  CHECK_TEXT(betamu::config::load_vehicle_string(ml, "ok.toml", p, error), error.c_str());
  STRCMP_EQUAL("\xce\x8a\"x\"", p.name);
  const std::string mll = edit("name =", "name = '''\xce\x8a'''");
  CHECK_TEXT(betamu::config::load_vehicle_string(mll, "ok.toml", p, error), error.c_str());
  STRCMP_EQUAL("\xce\x8a", p.name);
  // A UTF-8 byte order mark at the start is allowed.
  CHECK_TEXT(betamu::config::load_vehicle_string("\xef\xbb\xbf" + shipped_text(), "bom.toml", p, error),
             error.c_str());
  // Strings after every separator: dotted keys, arrays, inline tables.
  const std::string dotted = edit("name =", "name = \"\xc3\xa9\"  \t# \"\xc3\xa9");
  CHECK_TEXT(betamu::config::load_vehicle_string(dotted, "ok.toml", p, error), error.c_str());
  CHECK_FALSE(betamu::config::load_vehicle_string("vehicle.\"\xc3\xa9\" = 1\nx = [\"\xc3\xa9\",'\xc3\xa9',{a=\"\xc3\xa9\"}]\n",
                                                  "ok.toml", p, error));
  CHECK_TEXT(error.find("non-ASCII") == std::string::npos, error.c_str());
  CHECK_FALSE(betamu::config::load_vehicle_string("x = {a=\"\xc3\xa9\", b.c = '\xc3\xa9', \"\xc3\xa9\" = [\"\xc3\xa9\"]}\n",
                                                  "ok.toml", p, error));
  CHECK_TEXT(error.find("non-ASCII") == std::string::npos, error.c_str());
  // An escaped quote does not end the string; what follows is still inside it.
  const std::string esc = edit("name =", "name = \"a\\\"\xce\x8a\"");
  CHECK_TEXT(betamu::config::load_vehicle_string(esc, "ok.toml", p, error), error.c_str());
  STRCMP_EQUAL("a\"\xce\x8a", p.name);
}

namespace {

/// A valid value other than its default for section.key, as TOML text
/// (floats: halfway from the default to a bound; bools: the other one;
/// enumerations: the next name); empty when the key is none of the schema's.
std::string non_default_text(const std::string& section, const std::string& key) {
  char buf[64];
#define ND_F(s, k, m, req, def, lo, lox, hi, hix, unit, doc)                             \
  if (section == #s && key == #k) {                                                     \
    const double d = static_cast<double>(def), h = static_cast<double>(hi);             \
    const double v = d != h ? 0.5 * (d + h) : 0.5 * (d + static_cast<double>(lo));      \
    std::snprintf(buf, sizeof buf, "%.9g", v);                                         \
    return buf;                                                                         \
  }
#define ND_U(s, k, m, req, def, lo, hi, unit, doc) \
  if (section == #s && key == #k) return std::to_string((def) < (hi) ? (def) + 1u : (def) - 1u);
#define ND_B(s, k, m, req, def, doc) \
  if (section == #s && key == #k) return (def) ? "false" : "true";
#define ND_E(s, k, m, def, names, doc) \
  if (section == #s && key == #k)      \
    return std::string("\"") + names[(static_cast<unsigned>(def) + 1u) % (sizeof names / sizeof names[0])] + "\"";
#define ND_A(s, k, m, fallback, doc) \
  if (section == #s && key == #k) return "false";
  BETAMU_FLOAT_PARAMS(ND_F)
  BETAMU_UINT_PARAMS(ND_U)
  BETAMU_BOOL_PARAMS(ND_B)
  BETAMU_ENUM_PARAMS(ND_E)
  BETAMU_AXLE_PARAMS(ND_A)
#undef ND_F
#undef ND_U
#undef ND_B
#undef ND_E
#undef ND_A
  return "";
}

/// The shipped file up to its [inputs] section (so it ends inside [tire]),
/// without the optional [tire] keys that moved or have aliases.
std::string required_part() {
  std::string t = shipped_text();
  t = t.substr(0, t.find("[inputs]"));
  std::istringstream in(t);
  std::string line, out;
  while (std::getline(in, line)) {
    if (line.rfind("law =", 0) == 0 || line.rfind("rolling_resistance =", 0) == 0) continue;
    out += line + "\n";
  }
  return out;
}

}  // namespace

// Keys moved out of [observer] into the sections by subject: a file that
// still uses every old name loads to the same parameters (and the same
// configuration hash) as one written with the new names, each with a
// non-default value, with one warning line per old name and none for the new.
TEST(config_loader, deprecated_names_load_the_same_as_the_new_ones_and_hash_equal) {
  struct Alias {
    const char* old_section;
    const char* old_key;
    const char* section;
    const char* key;
  };
  const Alias aliases[] = {
#define ALIAS_ROW(os, ok, s, k) {#os, #ok, #s, #k},
      BETAMU_DEPRECATED_KEYS(ALIAS_ROW)
#undef ALIAS_ROW
  };
  const std::string sections[] = {"tire", "observer", "mu", "speed", "offsets"};
  std::string old_text = required_part() + "[observer]\n";
  std::string new_text = required_part();
  for (const std::string& sec : sections) {
    if (sec != "tire") new_text += "[" + sec + "]\n";
    for (const Alias& a : aliases) {
      if (sec != a.section) continue;
      const std::string v = non_default_text(a.section, a.key);
      CHECK_TEXT(!v.empty(), a.key);
      new_text += std::string(a.key) + " = " + v + "\n";
      old_text += std::string(a.old_key) + " = " + v + "\n";
    }
  }
  betamu::Params from_old{}, from_new{}, plain{};
  std::string error;
  std::vector<std::string> w_old, w_new, w_plain;
  CHECK_TEXT(betamu::config::load_vehicle_string(new_text, "new.toml", from_new, error, &w_new), error.c_str());
  CHECK_TEXT(betamu::config::load_vehicle_string(old_text, "old.toml", from_old, error, &w_old), error.c_str());
  CHECK_TEXT(betamu::config::load_vehicle_string(required_part(), "plain.toml", plain, error, &w_plain),
             error.c_str());
  CHECK(w_new.empty());
  CHECK(w_plain.empty());
  UNSIGNED_LONGS_EQUAL(sizeof aliases / sizeof aliases[0], w_old.size());
  for (std::size_t i = 0; i < w_old.size(); ++i) {
    const std::string want = std::string("old.toml: warning: ") + aliases[i].old_section + "." +
                             aliases[i].old_key + " is deprecated, read as " + aliases[i].section + "." +
                             aliases[i].key;
    STRCMP_EQUAL(want.c_str(), w_old[i].c_str());
    CHECK(w_old[i].find('\n') == std::string::npos);  // one line
  }
  CHECK(betamu::config_hash(from_old) == betamu::config_hash(from_new));
  CHECK(betamu::config_hash(from_new) != betamu::config_hash(plain));  // the values took effect
  // Member by member (the hash is no proof of equality).
#define SAME_F(s, k, m, req, def, lo, lox, hi, hix, unit, doc) \
  CHECK_TEXT(std::memcmp(&from_old.m, &from_new.m, sizeof from_old.m) == 0, #s "." #k);
#define SAME_U(s, k, m, req, def, lo, hi, unit, doc) CHECK_TEXT(from_old.m == from_new.m, #s "." #k);
#define SAME_B(s, k, m, req, def, doc) CHECK_TEXT(from_old.m == from_new.m, #s "." #k);
#define SAME_E(s, k, m, def, names, doc) CHECK_TEXT(from_old.m == from_new.m, #s "." #k);
#define SAME_A(s, k, m, fallback, doc) CHECK_TEXT(from_old.m == from_new.m, #s "." #k);
  BETAMU_FLOAT_PARAMS(SAME_F)
  BETAMU_UINT_PARAMS(SAME_U)
  BETAMU_BOOL_PARAMS(SAME_B)
  BETAMU_ENUM_PARAMS(SAME_E)
  BETAMU_AXLE_PARAMS(SAME_A)
#undef SAME_F
#undef SAME_U
#undef SAME_B
#undef SAME_E
#undef SAME_A
  // An old name beside its new one: accepted when they agree, refused when not.
  const std::string both_agree =
      edit("[observer]", "[observer]\nspeed_slip_tau = 100.0");  // = speed.slip_tau of the file
  CHECK_TEXT(betamu::config::load_vehicle_string(both_agree, "agree.toml", from_new, error, &w_new), error.c_str());
  expect_refused(edit("[observer]", "[observer]\nspeed_slip_tau = 10.0"), "observer.speed_slip_tau",
                 "is the deprecated name of speed.slip_tau and disagrees with it");
  // A refused value given by its old name: the warning says which key the error names.
  std::vector<std::string> w_bad;
  betamu::Params q = betamu::default_params();
  const std::string bad = edit("slip_tau =", "").substr(0, edit("slip_tau =", "").find("[observer]")) +
                          "[observer]\nspeed_slip_tau = \"slow\"\n";
  CHECK_FALSE(betamu::config::load_vehicle_string(bad, "bad.toml", q, error, &w_bad));
  STRCMP_CONTAINS("bad.toml: speed.slip_tau: expected a number", error.c_str());
  LONGS_EQUAL(1, w_bad.size());
  STRCMP_EQUAL("bad.toml: warning: observer.speed_slip_tau is deprecated, read as speed.slip_tau", w_bad[0].c_str());
}

// The two-motor keys: absent they mean inputs.motor_currents (the shipped
// file's hash is unchanged by writing them at that value); given, they
// decide per axle.
TEST(config_loader, axle_motor_current_keys_default_to_motor_currents) {
  betamu::Params base{}, same{}, front_only{}, none{}, rear_again{};
  std::string error;
  CHECK_TEXT(betamu::config::load_vehicle_string(shipped_text(), "a", base, error), error.c_str());
  CHECK(base.inputs.motor_currents_front == betamu::AxleInput::AsMotorCurrents);
  CHECK_TRUE(betamu::motor_currents_sent(base.inputs, 0));
  CHECK_TRUE(betamu::motor_currents_sent(base.inputs, 1));
  CHECK_TEXT(betamu::config::load_vehicle_string(
                 edit("motor_currents =", "motor_currents = true\nmotor_currents_front = true\nmotor_currents_rear = true"),
                 "b", same, error),
             error.c_str());
  CHECK(betamu::config_hash(same) == betamu::config_hash(base));
  CHECK(betamu::config_hash(same) == 0x20ad6af2f8d4caeeull);
  CHECK_TEXT(betamu::config::load_vehicle_string(
                 edit("motor_currents =", "motor_currents = true\nmotor_currents_rear = false"), "c", front_only, error),
             error.c_str());
  CHECK_TRUE(betamu::motor_currents_sent(front_only.inputs, 0));
  CHECK_FALSE(betamu::motor_currents_sent(front_only.inputs, 1));
  CHECK(betamu::config_hash(front_only) != betamu::config_hash(base));
  CHECK_TEXT(betamu::config::load_vehicle_string(edit("motor_currents =", "motor_currents = false"), "d", none, error),
             error.c_str());
  CHECK_FALSE(betamu::motor_currents_sent(none.inputs, 0));
  CHECK_FALSE(betamu::motor_currents_sent(none.inputs, 1));
  CHECK_TEXT(betamu::config::load_vehicle_string(
                 edit("motor_currents =", "motor_currents = false\nmotor_currents_rear = true"), "e", rear_again, error),
             error.c_str());
  CHECK_FALSE(betamu::motor_currents_sent(rear_again.inputs, 0));
  CHECK_TRUE(betamu::motor_currents_sent(rear_again.inputs, 1));
  expect_refused(edit("motor_currents =", "motor_currents = true\nmotor_currents_front = 1"),
                 "inputs.motor_currents_front", "expected a boolean");
}
