// What a replay saw, as betamu-linux's statistics say it (docs/replay-summary.md):
// frames per input accepted, rejected by reason, ignored, lost (counter-detected
// and gap-estimated), unknown identifiers, ticks, the FaultCode histogram, the
// share of ticks with BetaValid and with MuIdentified, the software version and
// the configuration hash. As JSON (schema 1) for --summary-json and as text
// for stderr.
#pragma once

#include <cstdint>
#include <string>

#include "betamu/params.hpp"
#include "betamu/replay/replay.hpp"

namespace betamu::replay {

/// Version of the JSON document's layout (its "schema" member).
inline constexpr int kSummarySchema = 1;

struct SummaryContext {
  std::string program = "betamu-replay";  ///< the program that replayed
  std::string version;                     ///< software version, e.g. "0.1.0"
  std::string git_revision;                ///< "unknown" outside a git checkout
  std::string log_path;                    ///< the log as given ("-": standard input)
  std::string interface;                   ///< --interface, empty when not given
  std::uint64_t other_events = 0;          ///< ASC event lines that are not frames
};

/// The summary as one JSON object (no trailing newline).
std::string summary_json(const ReplayResult& r, const Params& p, const SummaryContext& c);

/// The same, human-readable, several lines each ending in a newline.
std::string summary_text(const ReplayResult& r, const Params& p, const SummaryContext& c);

/// The name of an input frame in the CAN matrix ("IMU", "STEERING", ...).
const char* rx_msg_name(protocol::RxMsg msg);

}  // namespace betamu::replay
