// betamu-config-gen VEHICLE.toml OUT.hpp | --markdown
//
// The ECU build's configuration step: loads a vehicle file with the host
// loader (every rule enforced) and writes a header with the parameters as
// constant data, so the ECU never parses text. Floats are written as
// hexadecimal literals (exact), with the decimal value in a comment.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "betamu/params_hash.hpp"
#include "betamu/version/version.hpp"
#include "betamu/config/loader.hpp"

namespace {

std::string hexf(float v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%af", static_cast<double>(v));
  return buf;
}

/// The shortest decimal that reads back as the same float (0.012, not
/// 0.0120000001), for the documentation.
std::string decf(float v) {
  char buf[64];
  if (v == static_cast<float>(static_cast<long>(v)) && v > -1.0e7f && v < 1.0e7f) {
    std::snprintf(buf, sizeof buf, "%ld", static_cast<long>(v));  // 1000, not 1e+03
    return buf;
  }
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(v));
    if (std::strtof(buf, nullptr) == v) break;
  }
  return buf;
}

/// The key's tier (betamu::KeyTier); "?" for a key without one (test
/// params.every_key_has_one_tier fails on it).
const char* tier(const char* section, const char* key) {
  betamu::KeyTier t{};
  return betamu::key_tier(section, key, t) ? betamu::kKeyTierNames[static_cast<unsigned>(t)] : "?";
}

}  // namespace

/// The sections of the vehicle file, in the order the documentation lists them.
const char* const kSections[] = {"vehicle", "wheel", "tire", "inputs", "observer", "mu", "speed", "offsets"};

/// The key table of docs/configuration.md, from the schema itself, section by
/// section (within one: float, integer, bool, string keys, each in row order).
void print_markdown() {
  std::cout << "| key | tier | type | required | default | range | unit | meaning |\n"
            << "|---|---|---|---|---|---|---|---|\n"
            << "| vehicle.name | " << tier("vehicle", "name")
            << " | string | yes | | 1 to 31 characters | | short identifier |\n";
  for (const std::string sec : kSections) {
#define MD_F(s, key, m, req, def, lo, lox, hi, hix, unit, doc)                                  \
  if (sec == #s)                                                                                \
    std::cout << "| " #s "." #key " | " << tier(#s, #key) << " | float | " << (req ? "yes" : "no") << " | "                 \
              << (req ? std::string() : decf(def)) << " | " << (lox ? "(" : "[") << decf(lo) << ", " \
              << decf(hi) << (hix ? ")" : "]") << " | " unit " | " doc " |\n";
#define MD_U(s, key, m, req, def, lo, hi, unit, doc)                                        \
  if (sec == #s)                                                                            \
    std::cout << "| " #s "." #key " | " << tier(#s, #key) << " | integer | " << (req ? "yes" : "no") << " | " << def       \
              << " | [" << lo << ", " << hi << "] | " unit " | " doc " |\n";
#define MD_B(s, key, m, req, def, doc)                                                      \
  if (sec == #s)                                                                            \
    std::cout << "| " #s "." #key " | " << tier(#s, #key) << " | bool | " << (req ? "yes" : "no") << " | "                \
              << (def ? "true" : "false") << " | | | " doc " |\n";
#define MD_A(s, key, m, fallback, doc)                                                      \
  if (sec == #s)                                                                            \
    std::cout << "| " #s "." #key " | " << tier(#s, #key) << " | bool | no | " #s "." #fallback " | | | " doc " |\n";
#define MD_E(s, key, m, def, names, doc)                                                    \
  if (sec == #s) {                                                                          \
    std::string all;                                                                        \
    for (const char* n : names) all += (all.empty() ? "" : ", ") + std::string("\"") + n + "\""; \
    std::cout << "| " #s "." #key " | " << tier(#s, #key) << " | string | no | \"" << names[static_cast<unsigned>(def)]  \
              << "\" | " << all << " | | " doc " |\n";                                      \
  }
    BETAMU_FLOAT_PARAMS(MD_F)
    BETAMU_UINT_PARAMS(MD_U)
    BETAMU_BOOL_PARAMS(MD_B)
    BETAMU_AXLE_PARAMS(MD_A)
    BETAMU_ENUM_PARAMS(MD_E)
#undef MD_F
#undef MD_U
#undef MD_B
#undef MD_A
#undef MD_E
  }
}

/// The deprecated names (the loader still reads them, with a warning).
void print_deprecated_markdown() {
  std::cout << "| deprecated name | read as |\n|---|---|\n";
#define MD_D(os, ok, s, k) std::cout << "| " #os "." #ok " | " #s "." #k " |\n";
  BETAMU_DEPRECATED_KEYS(MD_D)
#undef MD_D
}

int main(int argc, char** argv) {
  std::string vehicle_path, out_path;
  bool markdown = false;
  bool default_vehicle = false;
  CLI::App app{"betamu-config-gen: the ECU build's configuration step. Loads VEHICLE.toml with the\n"
               "host loader (every rule of docs/configuration.md) and writes OUT.hpp with the\n"
               "parameters as constant data (floats as exact hexadecimal literals)."};
  app.add_option("VEHICLE", vehicle_path, "vehicle file (.toml)");
  app.add_option("OUT", out_path, "header to write (unchanged when its content would be)");
  app.add_flag("--markdown", markdown,
               "print the key table and the deprecated names of docs/configuration.md and exit");
  app.add_flag("--default-vehicle", default_vehicle,
               "name the constants kDefaultVehicle and kDefaultVehicleConfigHash and define "
               "default_params() (the host build's default vehicle) instead of kBuildParams");
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "betamu-config-gen")) return *rc;
  if (markdown) {
    if (!vehicle_path.empty()) {
      std::cerr << "betamu-config-gen: --markdown takes no VEHICLE or OUT\n"
                   "run betamu-config-gen --help for usage\n";
      return betamu::version::kExitBadArguments;
    }
    print_markdown();
    std::cout << "\n";
    print_deprecated_markdown();
    return 0;
  }
  if (out_path.empty()) {
    std::cerr << "betamu-config-gen: VEHICLE and OUT are required\n"
                 "run betamu-config-gen --help for usage\n";
    return betamu::version::kExitBadArguments;
  }
  betamu::Params p{};
  std::string error;
  if (!betamu::config::load_vehicle_file(vehicle_path, p, error)) {
    std::cerr << error << "\n";
    return betamu::config::kExitBadInput;
  }
  const std::string sym = default_vehicle ? "kDefaultVehicle" : "kBuildParams";
  const std::string hash_sym = default_vehicle ? "kDefaultVehicleConfigHash" : "kBuildConfigHash";
  const std::string make = default_vehicle ? "make_default_vehicle" : "make_build_params";
  std::ostringstream o;
  o << "// Generated by betamu-config-gen from " << vehicle_path << ". Do not edit.\n"
    << "#pragma once\n\n#include <cstdint>\n\n#include \"betamu/params.hpp\"\n\n"
    << "namespace betamu {\n\n"
    << "constexpr Params " << make << "() {\n"
    << "  Params p = schema_defaults();\n"
    << "  const char kName[] = \"" << p.name << "\";\n"
    << "  for (unsigned i = 0; i < sizeof(p.name); ++i) p.name[i] = i < sizeof(kName) ? kName[i] : '\\0';\n";
#define GEN_F(s, key, m, req, def, lo, lox, hi, hix, unit, doc) \
  o << "  p." #m " = " << hexf(p.m) << ";  // " << decf(p.m) << " " unit "\n";
#define GEN_U(s, key, m, req, def, lo, hi, unit, doc) o << "  p." #m " = " << p.m << "u;\n";
#define GEN_B(s, key, m, req, def, doc) o << "  p." #m " = " << (p.m ? "true" : "false") << ";\n";
#define GEN_A(s, key, m, fallback, doc)                                                      \
  o << "  p." #m " = static_cast<::betamu::AxleInput>(" << static_cast<unsigned>(p.m) << ");\n";
#define GEN_E(s, key, m, def, names, doc)                                                    \
  o << "  p." #m " = static_cast<decltype(p." #m ")>(" << static_cast<unsigned>(p.m) << ");  // " \
    << names[static_cast<unsigned>(p.m)] << "\n";
  BETAMU_FLOAT_PARAMS(GEN_F)
  BETAMU_UINT_PARAMS(GEN_U)
  BETAMU_BOOL_PARAMS(GEN_B)
  BETAMU_ENUM_PARAMS(GEN_E)
  BETAMU_AXLE_PARAMS(GEN_A)
  o << "  return p;\n}\n\n"
    << (default_vehicle ? "/// The default vehicle (its file, as loaded by the host loader).\n"
                        : "/// The parameters compiled into this build.\n")
    << "inline constexpr Params " << sym << " = " << make << "();\n"
    << "/// The configuration hash of " << sym << ": FNV-1a 64 over the canonical\n"
    << "/// parameter bytes (betamu::config_hash, docs/configuration.md); BETAMU_INFO\n"
    << "/// carries its low 24 bits.\n"
    << "inline constexpr std::uint64_t " << hash_sym << " = 0x" << std::hex << std::setw(16)
    << std::setfill('0') << betamu::config_hash(p) << std::dec << std::setfill(' ') << "ull;\n";
  if (default_vehicle) {
    o << "\n/// The default vehicle with every optional key it does not set at its\n"
      << "/// documented default: what host code and tests start from.\n"
      << "constexpr Params default_params() { return " << sym << "; }\n";
  }
  o << "\n}  // namespace betamu\n";
  const std::string text = o.str();
  // Write only when the content changes, so dependants are not rebuilt needlessly.
  {
    std::ifstream old(out_path);
    std::stringstream cur;
    cur << old.rdbuf();
    if (old && cur.str() == text) return 0;
  }
  std::ofstream out(out_path, std::ios::trunc);
  out << text;
  if (!out) {
    std::cerr << out_path << ": cannot write\n";
    return 1;
  }
  return 0;
}
