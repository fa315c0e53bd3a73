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
// Every format is read by one streaming record iterator (LogReader): the
// input is read in blocks (and inflated block by block), split into lines
// in a reused buffer and parsed in place, one record at a time; a record's
// interface name is a view into that buffer. Nothing is allocated per line,
// and the memory does not grow with the log (only with its longest line, at
// most kMaxLineBytes). Standard input and pipes are first copied to an
// unlinked temporary file, so that every input can be read twice (rewind()): the
// replay validates the whole log in a first pass before it writes anything
// (docs/interfaces.md).
//
// A log holding frames of more than one interface (ASC: channel) is refused
// unless LogReadOptions::interface selects one: merging two buses would feed
// one bus's frames into the other's receive checks.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "betamu/canlog/candump_log.hpp"

namespace betamu::canlog {

enum class LogFormat { Candump, Asc };

struct LogReadOptions {
  std::string interface;  ///< keep only this interface's frames ("" = the log must have one)
};

/// Interfaces listed by name in LogReadInfo (and in the error naming them);
/// more are counted, not named, so that a log of many names needs no more memory.
inline constexpr std::size_t kMaxListedInterfaces = 16;

/// The longest line the reader accepts, bytes. A candump frame line is at
/// most about 200 characters and an ASC one a few hundred; a longer line is
/// refused ("line longer than ...") rather than buffered without bound.
inline constexpr std::size_t kMaxLineBytes = 1u << 20;

struct LogReadInfo {
  LogFormat format = LogFormat::Candump;
  bool gzip = false;                    ///< the input was gzip-compressed
  std::uint64_t records = 0;            ///< records returned (of the selected interface)
  std::uint64_t other_events = 0;       ///< ASC lines that are neither frames nor error events
  std::uint64_t other_interfaces = 0;   ///< records of interfaces not selected
  std::vector<std::string> interfaces;  ///< interfaces (ASC: "ch<N>") seen, in first-seen order,
                                        ///< at most kMaxListedInterfaces
  bool more_interfaces = false;         ///< more than kMaxListedInterfaces were seen
};

/// One record as the iterator returns it. iface is valid until the next
/// call of next() or rewind().
struct RecordView {
  std::uint64_t time_us = 0;    ///< us on the log's clock
  std::string_view iface;       ///< "vcan0"; ASC: "ch1"
  hal::CanFrame frame;          ///< as LogRecord::frame
  char direction = '\0';        ///< 'R', 'T' or '\0'
  bool error_frame = false;     ///< as LogRecord::error_frame
};

/// A stream of records that can be read again from its start.
class RecordSource {
 public:
  virtual ~RecordSource() = default;
  /// The next record; false at the end or on an error (then error() is not empty).
  virtual bool next(RecordView& out) = 0;
  /// Back to the first record; false (with error()) when that is impossible.
  virtual bool rewind() = 0;
  /// "FILE:LINE: reason" or "FILE: reason"; empty while there is none.
  virtual const std::string& error() const = 0;
};

/// Records held in memory (tests, the simulator's logs), in vector order.
class VectorRecordSource final : public RecordSource {
 public:
  explicit VectorRecordSource(const std::vector<LogRecord>& records) : records_(records) {}
  bool next(RecordView& out) override;
  bool rewind() override {
    pos_ = 0;
    return true;
  }
  const std::string& error() const override { return error_; }

 private:
  const std::vector<LogRecord>& records_;
  std::size_t pos_ = 0;
  std::string error_;
};

/// The streaming reader of every format above.
class LogReader final : public RecordSource {
 public:
  LogReader();
  ~LogReader() override;
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  /// Opens a file, or standard input for "-". Standard input, and a path
  /// that is not a regular file (a pipe or FIFO such as <(zcat x)), are
  /// first copied to an unlinked temporary file in $TMPDIR, else /tmp, so that
  /// rewind() works. False with error() when it cannot be read, or is a BLF file.
  bool open(const std::string& path, const LogReadOptions& options);
  /// Reads `data` (not copied: it must outlive the reader); `name` prefixes errors.
  bool open_memory(std::string_view data, const std::string& name, const LogReadOptions& options);

  /// The next record of the selected interface. At the end of the log the
  /// interface rule is checked: more than one interface without a selection,
  /// or none of the selected one's frames, is an error.
  bool next(RecordView& out) override;
  bool rewind() override;
  const std::string& error() const override;
  /// Format, compression and counts so far (reset by rewind()).
  const LogReadInfo& info() const;
  /// The number of the line read last (1-based).
  std::uint64_t line_number() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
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

/// Reads a whole log of any format above into out (left empty on error),
/// through LogReader. On error returns false with "FILE:LINE: reason" or "FILE: reason".
bool read_any_log(const std::string& path, const LogReadOptions& options,
                  std::vector<LogRecord>& out, LogReadInfo& info, std::string& error);

}  // namespace betamu::canlog
