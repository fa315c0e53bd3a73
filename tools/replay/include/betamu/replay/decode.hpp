// Decoding betamu's published frames (BETA_MU, OBSERVER_STATE,
// FRICTION_DETAIL, and BETAMU_INFO once a second) out of a candump log, for the demo and the
// live-versus-replay comparison. Host code; uses the firmware's codec (no
// second copy of the matrix).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "betamu/canlog/candump_log.hpp"
#include "betamu/protocol/can_matrix.hpp"

namespace betamu::replay {

/// One published tick: a BETA_MU frame and the OBSERVER_STATE and
/// FRICTION_DETAIL frames that followed it (before the next BETA_MU).
struct PublishedTick {
  std::uint64_t time_us = 0;  ///< the BETA_MU frame's timestamp, us
  protocol::BetaMuSignals beta_mu;
  protocol::ObserverStateSignals observer_state;
  protocol::FrictionDetailSignals friction_detail;
  bool has_observer_state = false;
  bool has_friction_detail = false;
  std::uint8_t counter_beta_mu = 0;
  std::uint8_t counter_observer_state = 0;
  std::uint8_t counter_friction_detail = 0;
  /// A BETAMU_INFO frame followed the tick's frames (before the next BETA_MU).
  bool has_info = false;
  protocol::BetamuInfoSignals info;
  bool crc_ok = true;  ///< every frame of the tick has DLC 8 and the right CRC
  /// The tick had exactly one OBSERVER_STATE and then one FRICTION_DETAIL
  /// after its BETA_MU, in that order (the matrix's order).
  bool complete = false;
};

struct DecodeStats {
  std::uint64_t beta_mu_frames = 0;
  std::uint64_t observer_state_frames = 0;
  std::uint64_t friction_detail_frames = 0;
  std::uint64_t info_frames = 0;        ///< BETAMU_INFO (0x202)
  /// Ticks (BETA_MU frames) from one BETAMU_INFO to the next: the smallest
  /// and largest (0 with fewer than two), 100 at a 10 ms period.
  std::uint64_t info_interval_min = 0;
  std::uint64_t info_interval_max = 0;
  /// The first BETAMU_INFO's signals, and whether every later one said the same.
  protocol::BetamuInfoSignals info;
  bool info_consistent = true;
  std::uint64_t bad_crc = 0;            ///< published frames whose CRC is wrong
  std::uint64_t bad_dlc = 0;            ///< published frames whose DLC is not 8
  std::uint64_t repeated_counters = 0;  ///< a counter equal to the previous one of that id
  std::uint64_t skipped_counters = 0;   ///< counter steps other than +1 (lost frames)
};

/// Collects the published ticks of records in time order.
void decode_published(const std::vector<canlog::LogRecord>& records,
                      std::vector<PublishedTick>& out, DecodeStats& stats);

/// The time offset (us, added to `live` times) that maps a live recording
/// onto the clock of the log that was played into it: the first record of
/// `played` is looked up in `live` by identifier and data. Returns false when
/// it is not found, or when the two clocks are 2^63 us or more apart.
bool align_offset(const std::vector<canlog::LogRecord>& played,
                  const std::vector<canlog::LogRecord>& live, std::int64_t& offset_us);

/// CSV header and row for decoded ticks (the replay CSV's column names;
/// docs/control-task.md lists the columns). The row's t is time_us +
/// offset_us in seconds with 6 decimals, exact over the whole uint64 range
/// ('-' before the played log's clock began).
std::string decoded_csv_header();
std::string decoded_csv_row(const PublishedTick& t, std::int64_t offset_us);

}  // namespace betamu::replay
