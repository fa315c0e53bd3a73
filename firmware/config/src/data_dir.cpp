// The data directory relative to the running executable (data_dir.hpp).
#include "betamu/config/data_dir.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#ifndef BETAMU_DATA_FROM_BIN
#error "BETAMU_DATA_FROM_BIN (the data directory relative to the programs' directory) is set by CMake"
#endif

namespace betamu::config {

std::string data_dir() {
  if (const char* env = std::getenv("BETAMU_DATA_DIR")) {
    if (env[0] != '\0') return env;
  }
  // PATH_MAX on Linux; a longer executable path falls back to the working directory.
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  std::filesystem::path exe_dir = ".";
  if (n > 0) {
    buf[n] = '\0';
    exe_dir = std::filesystem::path(buf).parent_path();
  }
  return (exe_dir / BETAMU_DATA_FROM_BIN).lexically_normal().string();
}

}  // namespace betamu::config
