// candump log lines on the target, without heap or stdio: the on-target
// replay's adapter (candump_reader.hpp reads and writes the files through
// semihosting) over the project's one candump grammar,
// betamu/candump/candump_line.hpp, which tools/canlog uses on the host too.
// Built for the host as well, where tests/firmware/ecu checks it against
// tools/canlog. Error frames (ID with the 0x20000000 flag) are recognised and
// skipped by the replay; CAN FD frames likewise.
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
