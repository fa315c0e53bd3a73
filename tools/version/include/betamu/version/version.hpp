// The programs' --version (tools/version/CMakeLists.txt): the project version
// and the git revision found when the program was built; and the command-line
// parse every program shares (docs/interfaces.md: --help and --version exit 0,
// a usage error exits 2).
#pragma once

#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace betamu::version {

extern const char* const kVersion;      ///< project(VERSION) of CMakeLists.txt, e.g. "0.1.0"
extern const char* const kGitRevision;  ///< `git describe --always --dirty`, or "unknown"

/// Exit status of a program given bad arguments (docs/interfaces.md: exit 2
/// with a message on bad arguments or files).
constexpr int kExitBadArguments = 2;

/// "PROGRAM VERSION (git REVISION)", the line --version prints.
std::string version_line(const char* program);

/// Adds --version (version_line(program)) to app and parses the command line.
/// Returns the exit status when the program is to stop at once: 0 after
/// --help or --version (printed on stdout), kExitBadArguments after a usage
/// error ("PROGRAM: MESSAGE" and "run PROGRAM --help for usage" on stderr);
/// std::nullopt when the program is to go on.
std::optional<int> parse_command_line(CLI::App& app, int argc, const char* const* argv,
                                      const char* program);

}  // namespace betamu::version
