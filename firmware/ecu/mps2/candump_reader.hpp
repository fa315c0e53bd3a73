// Reading and writing candump logs on the target, through semihosting, with
// fixed buffers (no heap, no stdio): the on-target replay's I/O. Lines are
// parsed and formatted by candump_line.hpp.
#pragma once

#include <cstdint>

#include "candump_line.hpp"

namespace betamu::ecu {

/// Buffered line reader on a semihosting file handle.
class SemihostLineReader {
 public:
  explicit SemihostLineReader(int handle) : fd_(handle) {}
  /// Next line into line[0..cap) (NUL-terminated, '\r' and '\n' removed).
  /// False at end of file (or read error: error() true). A line longer than
  /// cap - 1 is cut (too_long() counts them).
  bool next(char* line, std::uint32_t cap, std::uint32_t& n);
  bool error() const { return error_; }
  std::uint32_t too_long() const { return too_long_; }

 private:
  bool fill();
  int fd_;
  char buf_[2048] = {};
  std::uint32_t len_ = 0;
  std::uint32_t pos_ = 0;
  bool eof_ = false;
  bool error_ = false;
  std::uint32_t too_long_ = 0;
};

/// Buffered writer on a semihosting file handle.
class SemihostWriter {
 public:
  explicit SemihostWriter(int handle) : fd_(handle) {}
  void write(const char* s, std::uint32_t n);
  bool flush();
  bool ok() const { return ok_; }

 private:
  int fd_;
  char buf_[4096] = {};
  std::uint32_t len_ = 0;
  bool ok_ = true;
};

}  // namespace betamu::ecu
