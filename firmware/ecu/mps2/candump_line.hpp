// candump log lines on the target, without heap or stdio: the parser and
// formatter of the on-target replay (candump_reader.hpp reads and writes the
// files through semihosting). Pure functions, built for the host too, where
// tests/firmware/ecu checks them against tools/canlog. The grammar is
// can-utils' (candump -l / -L, as tools/canlog writes it):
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

}  // namespace betamu::ecu
