// Host loader of vehicle files (docs/vehicle-file.md).
//
// Every rule of the specification is enforced: an unknown section or key, a
// missing required key, a value of the wrong type, NaN or infinity, and a value
// outside its physical range (firmware/params/include/betamu/params.hpp holds
// the schema) are refused with a message naming the file, the key and the
// reason. Nothing is returned on a half-valid file. Programs exit with status
// 2 on such an error (see exit_status_config_error).
#pragma once

#include <string>
#include <vector>

#include "betamu/params.hpp"

namespace betamu::config {

/// Exit status of every betamu program for a bad configuration or input file.
inline constexpr int kExitBadInput = 2;

/// Path of the shipped default vehicle file: data_dir()/vehicles/compact-4wm-ev.toml
/// (config/vehicles/compact-4wm-ev.toml of the source tree; data_dir.hpp).
const char* default_vehicle_path();

/// Loads the vehicle file at path into out. Returns true on success. On
/// failure returns false, leaves out untouched and sets error to
/// "FILE: KEY: reason" (or "FILE:LINE: reason" for a TOML syntax error, or
/// "FILE: reason" when the file cannot be read). A deprecated key name
/// (BETAMU_DEPRECATED_KEYS in params.hpp) is read as its new name with one
/// warning line "FILE: warning: OLD is deprecated, read as NEW": appended to
/// *warnings when given, else printed on stderr (also when the file is then
/// refused: an error may name the new key of a value the file gave by its old name).
bool load_vehicle_file(const std::string& path, Params& out, std::string& error,
                       std::vector<std::string>* warnings = nullptr);

/// The same for a document held in memory; file names it in messages.
bool load_vehicle_string(const std::string& text, const std::string& file, Params& out,
                         std::string& error, std::vector<std::string>* warnings = nullptr);

}  // namespace betamu::config
