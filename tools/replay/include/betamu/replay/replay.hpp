// Offline, deterministic replay of a candump log through the firmware's own
// control task (firmware/task) on a virtual clock (betamu-replay, see
// docs/control-task.md): tick k at t0 + k * period, t0 the first frame's timestamp;
// every frame with a timestamp <= the tick's time is delivered before the
// tick; ticks run while t0 + k * period <= the last frame's timestamp. A gap
// of more than kRestartGapUs between consecutive frames is replayed as a
// restart: no ticks inside it, the grid starts again at the first frame after
// it, and the control task treats the gap as an outage of its inputs (the
// observer is re-initialised once they are back; docs/control-task.md,
// betamu-replay).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "betamu/canlog/candump_log.hpp"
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
  std::uint64_t last_before_us = 0;  ///< the last frame before the gap, us
  std::uint64_t first_after_us = 0;  ///< the first frame after it, us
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

struct ReplayResult {
  std::vector<ReplayTick> ticks;
  std::vector<canlog::LogRecord> sent;  ///< every frame the firmware sent, stamped with its tick
  std::uint64_t skipped_fd = 0;         ///< CAN FD frames skipped
  std::uint64_t skipped_error = 0;      ///< error frames skipped
  std::uint64_t delivered = 0;          ///< classic frames handed to the task
  task::TaskStatistics stats;           ///< the task's statistics at the end
  protocol::RxCheckTable rx;            ///< the receive checks at the end (reasons, lost frames)
  bool expected[protocol::kRxMsgCount] = {};  ///< the vehicle has that input (it is checked)
  /// Frames whose identifier is not an input of the matrix (or extended or
  /// remote), per identifier: (id | 0x80000000 for extended) -> frames.
  std::vector<std::pair<std::uint32_t, std::uint64_t>> unknown_ids;
  std::vector<ReplayGap> gaps;          ///< gaps replayed as restarts, in log order
};

/// Replays records (any order; delivered in timestamp order, stable). Returns
/// false with error set when there is nothing to replay.
bool run_replay(const std::vector<canlog::LogRecord>& records, const ReplayOptions& options,
                ReplayResult& out, std::string& error);

/// The CSV header row of write_csv (no newline).
std::string csv_header();
/// One CSV row for a tick (no newline): SI units, angles in rad, t in s on the log's clock.
std::string csv_row(const ReplayTick& tick);

/// "1700000000.123456" from integer microseconds.
std::string format_time_s(std::uint64_t time_us);

}  // namespace betamu::replay
