#include "betamu/version/version.hpp"

namespace betamu::version {

std::string version_line(const char* program) {
  return std::string(program) + " " + kVersion + " (git " + kGitRevision + ")";
}

}  // namespace betamu::version
