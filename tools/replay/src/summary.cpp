#include "betamu/replay/summary.hpp"

#include <cinttypes>
#include <cstdio>

#include "betamu/json/json.hpp"
#include "betamu/params_hash.hpp"

namespace betamu::replay {

namespace {

constexpr int kFaultCodes = 16;  ///< FaultCode is a 4-bit signal: 0..15


std::string hex_id(std::uint32_t id, bool extended) {
  char buf[16];
  std::snprintf(buf, sizeof buf, extended ? "0x%08" PRIX32 : "0x%03" PRIX32, id);
  return buf;
}

std::string hash_hex(std::uint64_t h) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016" PRIx64, h);
  return buf;
}

struct TickCounts {
  std::uint64_t ticks = 0;
  std::uint64_t beta_valid = 0;
  std::uint64_t mu_identified = 0;
  std::uint64_t fault[kFaultCodes] = {};
};

TickCounts count_ticks(const ReplayResult& r) {
  TickCounts c;
  c.ticks = r.tick_count;
  c.beta_valid = r.beta_valid_ticks;
  c.mu_identified = r.mu_identified_ticks;
  for (int k = 0; k < kFaultCodes; ++k) c.fault[k] = r.fault_code_ticks[k];
  return c;
}

std::string share_json(std::uint64_t n, std::uint64_t of) {
  if (of == 0) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6f", static_cast<double>(n) / static_cast<double>(of));
  return buf;
}

std::string u64(std::uint64_t v) { return std::to_string(v); }

}  // namespace

const char* rx_msg_name(protocol::RxMsg msg) {
  switch (msg) {
    case protocol::RxMsg::Imu: return "IMU";
    case protocol::RxMsg::Steering: return "STEERING";
    case protocol::RxMsg::WheelSpeedFront: return "WHEEL_SPEED_FRONT";
    case protocol::RxMsg::WheelSpeedRear: return "WHEEL_SPEED_REAR";
    case protocol::RxMsg::MotorCurrentFront: return "MOTOR_CURRENT_FRONT";
    case protocol::RxMsg::MotorCurrentRear: return "MOTOR_CURRENT_REAR";
    case protocol::RxMsg::GroundSpeed: return "GROUND_SPEED";
    case protocol::RxMsg::Count: break;
  }
  return "?";
}

std::string summary_json(const ReplayResult& r, const Params& p, const SummaryContext& c) {
  const TickCounts tc = count_ticks(r);
  std::string o = "{";
  o += "\"schema\":" + std::to_string(kSummarySchema);
  o += ",\"program\":" + betamu::json::quoted(c.program);
  o += ",\"software\":{\"version\":" + betamu::json::quoted(c.version) +
       ",\"git_revision\":" + betamu::json::quoted(c.git_revision) + "}";
  o += ",\"configuration\":{\"vehicle\":" + betamu::json::quoted(p.name) +
       ",\"hash_algorithm\":" + betamu::json::quoted(kConfigHashAlgorithm) +
       ",\"hash\":" + betamu::json::quoted(hash_hex(config_hash(p))) +
       ",\"period_ms\":" + std::to_string(p.observer.period_ms) + "}";
  o += ",\"log\":{\"path\":" + betamu::json::quoted(c.log_path) + ",\"interface\":" +
       (c.interface.empty() ? std::string("null") : betamu::json::quoted(c.interface)) + "}";
  o += ",\"ticks\":" + u64(tc.ticks);
  o += ",\"frames\":{\"delivered\":" + u64(r.delivered) + ",\"skipped_fd\":" + u64(r.skipped_fd) +
       ",\"skipped_error\":" + u64(r.skipped_error) + ",\"other_events\":" + u64(c.other_events) +
       "}";
  o += ",\"inputs\":[";
  for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
    const auto m = static_cast<protocol::RxMsg>(i);
    const protocol::RxCheckEntry& e = r.rx.entry(m);
    if (i > 0) o += ',';
    o += "{\"name\":" + betamu::json::quoted(rx_msg_name(m)) +
         ",\"id\":" + betamu::json::quoted(hex_id(protocol::rx_id_of(m), false)) +
         ",\"expected\":" + (r.expected[i] ? "true" : "false") +
         ",\"ignored\":" + u64(r.stats.ignored[i]);
    if (r.expected[i]) {
      o += ",\"accepted\":" + u64(r.stats.accepted[i]) + ",\"rejected\":{\"total\":" +
           u64(r.stats.rejected[i]) + ",\"crc\":" + u64(e.crc_failures) +
           ",\"counter\":" + u64(e.counter_failures) + ",\"dlc\":" + u64(e.dlc_failures) +
           "},\"lost\":{\"total\":" + u64(e.lost_frames) +
           ",\"counter_detected\":" + u64(e.lost_counter) +
           ",\"gap_estimated\":" + u64(e.lost_gap) + "}";
    } else {
      // Not checked: the vehicle does not have this input.
      o += ",\"accepted\":null,\"rejected\":null,\"lost\":null";
    }
    o += "}";
  }
  o += "]";
  o += ",\"unknown_ids\":{\"frames\":" + u64(r.stats.unknown_frames) + ",\"ids\":[";
  for (std::size_t k = 0; k < r.unknown_ids.size(); ++k) {
    const std::uint32_t key = r.unknown_ids[k].first;
    const bool ext = (key & 0x80000000u) != 0u;
    if (k > 0) o += ',';
    o += "{\"id\":" + betamu::json::quoted(hex_id(key & 0x1FFFFFFFu, ext)) +
         ",\"extended\":" + (ext ? "true" : "false") +
         ",\"frames\":" + u64(r.unknown_ids[k].second) + "}";
  }
  o += "]}";
  o += ",\"fault_code_ticks\":[";
  for (int k = 0; k < kFaultCodes; ++k) {
    if (k > 0) o += ',';
    o += u64(tc.fault[k]);
  }
  o += "]";
  o += ",\"beta_valid_share\":" + share_json(tc.beta_valid, tc.ticks);
  o += ",\"mu_identified_share\":" + share_json(tc.mu_identified, tc.ticks);
  o += ",\"restarts\":[";
  for (std::size_t k = 0; k < r.gaps.size(); ++k) {
    if (k > 0) o += ',';
    o += "{\"last_before_s\":" + format_time_s(r.gaps[k].last_before_us) +
         ",\"first_after_s\":" + format_time_s(r.gaps[k].first_after_us) + "}";
  }
  o += "]}";
  return o;
}

std::string summary_text(const ReplayResult& r, const Params& p, const SummaryContext& c) {
  const TickCounts tc = count_ticks(r);
  std::string o = c.program + " summary\n";
  o += "  software: " + c.program + " " + c.version + " (git " + c.git_revision +
       "); configuration hash " + kConfigHashAlgorithm + " " + hash_hex(config_hash(p)) + " (" +
       p.name + ")\n";
  char buf[256];
  if (tc.ticks > 0) {
    std::snprintf(buf, sizeof buf, "  ticks: %" PRIu64 "; BetaValid %.1f %%, MuIdentified %.1f %%\n",
                  tc.ticks, 100.0 * static_cast<double>(tc.beta_valid) / static_cast<double>(tc.ticks),
                  100.0 * static_cast<double>(tc.mu_identified) / static_cast<double>(tc.ticks));
  } else {
    std::snprintf(buf, sizeof buf, "  ticks: 0\n");
  }
  o += buf;
  // The control task's input alignment (docs/control-task.md, "Input
  // alignment"): the replay's execution time is 0, so the data age is D but
  // on the ticks that held an input.
  std::snprintf(buf, sizeof buf,
                "  input alignment: delay %" PRIu64 " us (chosen from the measured sender phases: %"
                PRIu64 " us%s); data age max %" PRIu64 " us; ticks holding an input %" PRIu64 "\n",
                r.stats.align_delay_us, r.stats.align_delay_chosen_us,
                r.stats.align_chosen ? "" : ", not chosen",
                r.stats.data_age_max_us, r.stats.align_held_ticks);
  o += buf;
  o += "  frames per ID: accepted rejected ignored\n";
  for (std::uint32_t i = 0; i < protocol::kRxMsgCount; ++i) {
    const auto m = static_cast<protocol::RxMsg>(i);
    const protocol::RxCheckEntry& e = r.rx.entry(m);
    if (r.expected[i]) {
      std::snprintf(buf, sizeof buf,
                    "    0x%03" PRIX32 ": %" PRIu32 " %" PRIu32 " %" PRIu32 " (crc %" PRIu32
                    ", counter %" PRIu32 ", dlc %" PRIu32 ", lost %" PRIu32
                    ": counter-detected %" PRIu32 ", gap-estimated %" PRIu32 ")\n",
                    protocol::rx_id_of(m), r.stats.accepted[i], r.stats.rejected[i],
                    r.stats.ignored[i], e.crc_failures, e.counter_failures, e.dlc_failures,
                    e.lost_frames, e.lost_counter, e.lost_gap);
    } else {
      std::snprintf(buf, sizeof buf,
                    "    0x%03" PRIX32 ": - - %" PRIu32 " (not an input of this vehicle)\n",
                    protocol::rx_id_of(m), r.stats.ignored[i]);
    }
    o += buf;
  }
  o += "  unknown ids: " + u64(r.stats.unknown_frames) + " frames";
  for (std::size_t k = 0; k < r.unknown_ids.size() && k < 8; ++k) {
    const std::uint32_t key = r.unknown_ids[k].first;
    o += (k == 0 ? " (" : ", ") + hex_id(key & 0x1FFFFFFFu, (key & 0x80000000u) != 0u) + " x" +
         u64(r.unknown_ids[k].second);
  }
  if (r.unknown_ids.size() > 8) o += ", ...";
  if (!r.unknown_ids.empty()) o += ")";
  o += "\n  fault codes (ticks):";
  bool first = true;
  for (int k = 0; k < kFaultCodes; ++k) {
    if (tc.fault[k] == 0) continue;
    o += (first ? " " : ", ") + std::to_string(k) + ": " + u64(tc.fault[k]);
    first = false;
  }
  o += "\n";
  return o;
}

}  // namespace betamu::replay
