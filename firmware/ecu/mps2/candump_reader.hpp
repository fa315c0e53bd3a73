// Reading and writing candump logs on the target, through semihosting, with
// fixed buffers (no heap, no stdio): the on-target replay's I/O. The line
// grammar is can-utils' (candump -l / -L, as tools/canlog writes it):
//   (SECONDS.MICROS) IFACE ID#DATA      classic data frame, ID 3 or 8 hex digits
//   (SECONDS.MICROS) IFACE ID#R[LEN]    remote frame
//   (SECONDS.MICROS) IFACE ID##F DATA   CAN FD frame (skipped by the replay)
// Error frames (ID with the 0x20000000 flag) are recognised and skipped.
#pragma once

#include <cstdint>

#include "betamu/hal/can_frame.hpp"

namespace betamu::ecu {

struct LogLine {
  std::uint64_t time_us = 0;
  char iface[16] = {};
  hal::CanFrame frame;
  bool error_frame = false;
};

/// Parses one line (without its newline). False when it is not a frame line.
bool parse_candump_line(const char* s, std::uint32_t n, LogLine& out);

/// Formats a frame line as tools/canlog's format_line does; returns its
/// length (without NUL), 0 when it does not fit.
std::uint32_t format_candump_line(std::uint64_t time_us, const char* iface,
                                  const hal::CanFrame& f, char* out, std::uint32_t cap);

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
