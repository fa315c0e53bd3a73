// candump log files: the text format `candump -l` writes to a file and
// `candump -L` writes to stdout, one frame a line:
//
//   (1700000000.123456) vcan0 123#1122334455667788
//
// The grammar (docs/can-protocol.md, "Log files") is betamu/candump/candump_line.hpp,
// the same header-only parser and formatter the on-target replay uses; the
// functions here wrap it with the host's types and words its errors.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "betamu/candump/candump_line.hpp"
#include "betamu/hal/can_frame.hpp"

namespace betamu::canlog {

struct LogRecord {
  std::uint64_t time_us = 0;   ///< "(1700000000.123456)" -> 1700000000123456 us
  std::string iface;           ///< "vcan0"
  hal::CanFrame frame;         ///< id without flag bits; extended/remote/fd/flags set
  char direction = '\0';        ///< 'R' received, 'T' transmitted, '\0' not stated
  bool error_frame = false;    ///< CAN_ERR_FLAG (0x20000000) set in an 8-digit id;
                               ///< frame.id is then the error class (low 29 bits),
                               ///< frame.extended is false
};

/// The message for a parse error of the grammar (no file/line prefix).
std::string reason_of(candump::Status status, const candump::Line& line);

/// Parses one line. Returns true and sets is_record = true for a frame line;
/// returns true with is_record = false for a blank line or a '#' comment line;
/// returns false with `reason` (no file/line prefix) for a malformed line.
/// A trailing "\r" or "\n" and surrounding white space are ignored.
bool parse_line(std::string_view line, LogRecord& out, bool& is_record, std::string& reason);

/// Parses the frame part alone ("123#1122", "12345678#R", "123##1AABB").
bool parse_frame(std::string_view text, hal::CanFrame& frame, bool& error_frame,
                 std::string& reason);

/// Formats one record as candump -L writes it:
/// "(1700000000.123456) vcan0 123#1122334455667788".
/// r.iface is written as given: it must be a valid interface name (non-empty,
/// no white space) for the line to parse back.
std::string format_line(const LogRecord& r);

/// Formats the frame part alone, as can-utils' sprint_canframe does without
/// separators: 3 hex digits for 11-bit ids, 8 for 29-bit and error frames,
/// "R" or "R<len>" for remote frames, "##<flags>" for FD, upper-case hex.
/// len is clamped to 8 (classic) or 64 (FD).
std::string format_frame(const hal::CanFrame& frame, bool error_frame = false);

/// Reads a whole file into out (cleared first; left empty on error). On error
/// returns false with error = "FILE:LINE: reason" (or "FILE: reason" when the
/// file cannot be opened or read). Blank and comment lines are skipped.
bool read_log(const std::string& path, std::vector<LogRecord>& out, std::string& error);

/// Writes records, one format_line each. Returns false with "FILE: reason" on
/// I/O error.
bool write_log(const std::string& path, const std::vector<LogRecord>& records,
               std::string& error);

}  // namespace betamu::canlog
