// Reading the CAN logs other tools write: one entry point for every format
// betamu-replay and betamu-decode accept (docs/can-protocol.md, "Log files").
//
//   - candump -l / -L text (candump_log.hpp), including the trailing
//     direction field " R" / " T" that python-can and asc2log write;
//   - Vector ASC as can-utils' log2asc and python-can's ASCWriter write it:
//     "base hex" or "base dec", "timestamps absolute" or "relative",
//     Rx/Tx, data ("d") and remote ("r") frames, 29-bit ids with a trailing
//     'x'. CAN FD frames and error events are kept as records flagged fd or
//     error_frame, which the replay skips and counts as it does candump's;
//     other events (status, statistics, comments) are skipped and counted.
//     An ASC clock starts at the measurement's start (0 s), not at a date;
//   - any of these gzip-compressed (recognised by its magic bytes, not by
//     the file name);
//   - standard input for the path "-".
// A Vector BLF file (binary) is refused with a message naming a conversion
// command that works on Debian 12 (python3-can's can.logconvert).
//
// A log holding frames of more than one interface (ASC: channel) is refused
// unless LogReadOptions::interface selects one: merging two buses would feed
// one bus's frames into the other's receive checks.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "betamu/canlog/candump_log.hpp"

namespace betamu::canlog {

enum class LogFormat { Candump, Asc };

struct LogReadOptions {
  std::string interface;  ///< keep only this interface's frames ("" = the log must have one)
};

struct LogReadInfo {
  LogFormat format = LogFormat::Candump;
  bool gzip = false;                    ///< the input was gzip-compressed
  std::uint64_t other_events = 0;       ///< ASC lines that are neither frames nor error events
  std::uint64_t other_interfaces = 0;   ///< records of interfaces not selected
  std::vector<std::string> interfaces;  ///< every interface (ASC: "ch<N>") seen, in first-seen order
};

/// The interface name an ASC channel number becomes: channel 1 -> "ch1".
std::string asc_channel_name(std::string_view channel);

/// Parses one ASC line (no file/line prefix in `reason`). `relative`
/// (timestamps relative) and `hex` (base hex) come from the header; `last_us`
/// is the previous event's time (for relative timestamps; updated). Returns
/// true with is_record for a frame or error event, true without it for a line
/// to skip (header, trigger block, other events: `other_event` says which of
/// the two), false for a malformed frame line.
bool parse_asc_line(std::string_view line, bool hex, bool relative, std::uint64_t& last_us,
                    LogRecord& out, bool& is_record, bool& other_event, std::string& reason);

/// Reads a whole log of any format above into out (left empty on error).
/// On error returns false with "FILE:LINE: reason" or "FILE: reason".
bool read_any_log(const std::string& path, const LogReadOptions& options,
                  std::vector<LogRecord>& out, LogReadInfo& info, std::string& error);

}  // namespace betamu::canlog
