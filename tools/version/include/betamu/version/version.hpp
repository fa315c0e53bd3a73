// The programs' --version (tools/version/CMakeLists.txt): the project version
// and the git revision found when the program was built.
#pragma once

#include <string>

namespace betamu::version {

extern const char* const kVersion;      ///< project(VERSION) of CMakeLists.txt, e.g. "0.1.0"
extern const char* const kGitRevision;  ///< `git describe --always --dirty`, or "unknown"

/// "PROGRAM VERSION (git REVISION)", the line --version prints.
std::string version_line(const char* program);

}  // namespace betamu::version
