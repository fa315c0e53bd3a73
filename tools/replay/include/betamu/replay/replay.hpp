// Offline, deterministic replay of a CAN log through the firmware's own
// control task (firmware/task) on a virtual clock (betamu-replay, see
// docs/control-task.md), streaming: records are read one at a time in file
// order and delivered as the task's frame source asks for them, so the
// memory does not grow with the log.
//
// Two passes over the records: the first checks the whole log (any bad line
// fails before a tick runs) and finds the segments below; the second runs the
// ticks. Tick k of a segment is at t0 + k * period, t0 the segment's first
// frame's timestamp; every frame of the file up to the first one stamped
// after the tick's time is delivered before the tick; ticks run while
// t0 + k * period <= the segment's latest timestamp. A frame stamped earlier
// than one before it in the file is not reordered: it is delivered with the
// frames around it, and the control task takes its receive time as the
// previous frame's, as it does for every late frame (docs/control-task.md,
// "One tick"). A jump of more than kRestartGapUs between consecutive frames,
// forwards or backwards, is replayed as a restart: no ticks inside it, the
// grid starts again at the first frame after it, and the control task treats
// the gap as an outage of its inputs (the observer is re-initialised once
// they are back).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "betamu/canlog/candump_log.hpp"
#include "betamu/canlog/log_reader.hpp"
#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"
#include "betamu/task/control_task.hpp"

namespace betamu::replay {

/// A gap between consecutive frames longer than this, us, is a restart
/// (see above). 60 s: a recording of one drive has its frames every period
/// (10 ms), and the task's longest input timeout (the 0.5 s outage that
/// re-initialises the observer) and mu hold (observer.mu_hold_s, seconds) are
/// far shorter, so after a gap this long the estimator restarts anyway;
/// ticking through it would only add ticks with every input missing (6,000 at
/// most at 10 ms), while a log whose clock jumps by days (two recordings
/// joined) would need one tick per period of the jump and unbounded memory.
inline constexpr std::uint64_t kRestartGapUs = 60000000;

/// A gap of the log replayed as a restart.
struct ReplayGap {
  std::uint64_t last_before_us = 0;  ///< the latest timestamp before the gap, us
  std::uint64_t first_after_us = 0;  ///< the first frame after it, us (earlier than
                                     ///< last_before_us when the clock jumped back)
};

struct ReplayOptions {
  Params params = default_params();  ///< the vehicle; observer.period_ms is the tick period
  bool linear_baseline = true;       ///< run the shadow linear estimator (beta_linear)
};

/// One tick of the replay.
struct ReplayTick {
  std::uint64_t time_us = 0;  ///< tick time on the log's clock, us
  task::TickReport report;    ///< what the control task computed and published
};

/// Receives each tick as it is replayed (the streaming interface).
class TickSink {
 public:
  virtual ~TickSink() = default;
  /// Called once after the first pass checked the whole log, before the
  /// first tick, with the interface of the log's first record (the sent
  /// frames' interface). False stops the replay (an output cannot be opened).
  virtual bool begin(std::string_view iface) {
    (void)iface;
    return true;
  }
  /// The tick and the frames the firmware sent at it (stamped with the tick's time).
  /// False stops the replay (an output error).
  virtual bool on_tick(const ReplayTick& tick, const hal::CanFrame* sent, std::size_t n_sent) = 0;
};

/// Distinct unknown identifiers listed in ReplayResult::unknown_ids (the
/// rest are counted in unknown_ids_unlisted): the list stays bounded on any log.
inline constexpr std::size_t kMaxListedUnknownIds = 1024;

struct ReplayResult {
  /// Only when collected (run_replay; the streaming replay passes them to its TickSink).
  std::vector<ReplayTick> ticks;
  std::vector<canlog::LogRecord> sent;  ///< every frame the firmware sent, stamped with its tick
  std::uint64_t tick_count = 0;         ///< ticks replayed
  std::uint64_t beta_valid_ticks = 0;   ///< ... with BetaValid 1
  std::uint64_t mu_identified_ticks = 0;  ///< ... with MuIdentified 1
  std::uint64_t fault_code_ticks[16] = {};  ///< ... per FaultCode (4 bits)
  std::uint64_t records = 0;            ///< records of the log (every kind)
  std::uint64_t late_frames = 0;        ///< records stamped earlier than one before them
  std::uint64_t skipped_fd = 0;         ///< CAN FD frames skipped
  std::uint64_t skipped_error = 0;      ///< error frames skipped
  std::uint64_t delivered = 0;          ///< classic frames handed to the task
  task::TaskStatistics stats;           ///< the task's statistics at the end
  protocol::RxCheckTable rx;            ///< the receive checks at the end (reasons, lost frames)
  bool expected[protocol::kRxMsgCount] = {};  ///< the vehicle has that input (it is checked)
  /// Frames whose identifier is not an input of the matrix (or extended or
  /// remote), per identifier: (id | 0x80000000 for extended) -> frames.
  std::vector<std::pair<std::uint32_t, std::uint64_t>> unknown_ids;
  std::uint64_t unknown_ids_unlisted = 0;  ///< frames of identifiers beyond kMaxListedUnknownIds
  std::vector<ReplayGap> gaps;          ///< gaps replayed as restarts, in log order
};

/// A record source parsed once: the first pass's records (as next() returns
/// them) are kept in binary, 24 bytes a classic frame, in an
/// unlinked temporary file ($TMPDIR, else /tmp), and rewind() after a whole
/// first pass reads them back from there instead of parsing the log again
/// (docs/performance.md). The memory stays one buffer; the file, smaller
/// than a candump log of the same records, goes when the source does. When
/// the file cannot be made or written, or rewind() comes before the end,
/// the input itself is rewound and read again (as without the spool).
class SpooledSource final : public canlog::RecordSource {
 public:
  explicit SpooledSource(canlog::RecordSource& in);
  ~SpooledSource() override;
  SpooledSource(const SpooledSource&) = delete;
  SpooledSource& operator=(const SpooledSource&) = delete;
  bool next(canlog::RecordView& out) override;
  bool rewind() override;
  const std::string& error() const override;
  /// The records come from the temporary file (after a rewind).
  bool replaying() const { return mode_ == Mode::Replay; }

 private:
  enum class Mode { Record, Pass, Replay };
  bool put(const canlog::RecordView& r);
  bool flush();
  bool refill(std::size_t need);
  void stop_spooling();

  canlog::RecordSource& in_;
  Mode mode_ = Mode::Record;  ///< Record: reading in_, writing the file; Pass: in_ only
  int fd_ = -1;
  bool at_end_ = false;       ///< the first pass read in_ to its end without error
  std::vector<char> buf_;     ///< write or read buffer
  std::size_t pos_ = 0;       ///< read position in buf_
  std::size_t len_ = 0;       ///< bytes in buf_
  bool file_eof_ = false;
  std::string iface_;         ///< the interface of the last record written or read
  std::string error_;
};

/// Replays a record stream (see above): each tick goes to `sink` (may be
/// null); out gets the counts, not the ticks. Returns false with error set
/// when the log is bad (the source's error: nothing was given to the sink
/// then), has no frame, or the sink failed.
bool replay_stream(canlog::RecordSource& records, const ReplayOptions& options, TickSink* sink,
                   ReplayResult& out, std::string& error);

/// Replays records in vector order, collecting every tick and sent frame in
/// out.ticks and out.sent. Returns false with error set when there is
/// nothing to replay.
bool run_replay(const std::vector<canlog::LogRecord>& records, const ReplayOptions& options,
                ReplayResult& out, std::string& error);

/// The CSV header row of write_csv (no newline).
std::string csv_header();
/// One CSV row for a tick (no newline): SI units, angles in rad, t in s on the log's clock.
std::string csv_row(const ReplayTick& tick);

/// "1700000000.123456" from integer microseconds.
std::string format_time_s(std::uint64_t time_us);

}  // namespace betamu::replay
