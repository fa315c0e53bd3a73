#include "betamu/replay/decode.hpp"

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "betamu/replay/replay.hpp"

namespace betamu::replay {

void decode_published(const std::vector<canlog::LogRecord>& records,
                      std::vector<PublishedTick>& out, DecodeStats& stats) {
  out.clear();
  stats = DecodeStats{};
  // Per published identifier (0 BETA_MU, 1 OBSERVER_STATE, 2 FRICTION_DETAIL,
  // 3 BETAMU_INFO): the previous counter, for the repeated / skipped counts.
  bool have_prev[4] = {false, false, false, false};
  std::uint8_t prev[4] = {0, 0, 0, 0};
  std::uint64_t last_info_tick = 0;  ///< beta_mu_frames at the previous BETAMU_INFO
  bool pending = false;
  int next_expected = 1;  ///< which frame of the tick comes next in the matrix's order
  PublishedTick cur;
  auto check_frame = [&](const hal::CanFrame& f, int k) {
    bool ok = true;
    if (f.len != 8) {
      ++stats.bad_dlc;
      ok = false;
    } else if (protocol::frame_crc(f.id, f.data) != f.data[7]) {
      ++stats.bad_crc;
      ok = false;
    }
    const std::uint8_t c = protocol::frame_counter(f);
    if (have_prev[k]) {
      if (c == prev[k]) {
        ++stats.repeated_counters;
      } else if (c != protocol::next_counter(prev[k])) {
        ++stats.skipped_counters;
      }
    }
    have_prev[k] = true;
    prev[k] = c;
    return ok;
  };
  auto close_tick = [&]() {
    if (!pending) return;
    cur.complete = cur.complete && next_expected == 3;
    out.push_back(cur);
    pending = false;
  };
  for (const canlog::LogRecord& r : records) {
    const hal::CanFrame& f = r.frame;
    if (r.error_frame || f.extended || f.remote || f.fd) continue;
    if (f.id == protocol::kIdBetaMu) {
      ++stats.beta_mu_frames;
      close_tick();
      cur = PublishedTick{};
      cur.time_us = r.time_us;
      cur.crc_ok = check_frame(f, 0);
      cur.counter_beta_mu = protocol::frame_counter(f);
      protocol::unpack_beta_mu(f, cur.beta_mu);
      cur.complete = true;
      next_expected = 1;
      pending = true;
    } else if (f.id == protocol::kIdObserverState) {
      ++stats.observer_state_frames;
      const bool ok = check_frame(f, 1);
      if (pending) {
        cur.crc_ok = cur.crc_ok && ok;
        cur.complete = cur.complete && next_expected == 1;
        next_expected = 2;
        cur.counter_observer_state = protocol::frame_counter(f);
        cur.has_observer_state = protocol::unpack_observer_state(f, cur.observer_state);
      }
    } else if (f.id == protocol::kIdFrictionDetail) {
      ++stats.friction_detail_frames;
      const bool ok = check_frame(f, 2);
      if (pending) {
        cur.crc_ok = cur.crc_ok && ok;
        cur.complete = cur.complete && next_expected == 2;
        next_expected = 3;
        cur.counter_friction_detail = protocol::frame_counter(f);
        cur.has_friction_detail = protocol::unpack_friction_detail(f, cur.friction_detail);
      }
    } else if (f.id == protocol::kIdBetamuInfo) {
      // Once a second after the tick's three frames; it does not make a tick
      // incomplete, nor does its absence.
      const bool ok = check_frame(f, 3);
      protocol::BetamuInfoSignals info;
      const bool unpacked = protocol::unpack_betamu_info(f, info);
      if (stats.info_frames == 0u) {
        stats.info = info;
      } else {
        stats.info_consistent = stats.info_consistent && unpacked &&
                                info.version_major == stats.info.version_major &&
                                info.version_minor == stats.info.version_minor &&
                                info.version_patch == stats.info.version_patch &&
                                info.config_hash24 == stats.info.config_hash24;
        const std::uint64_t interval = stats.beta_mu_frames - last_info_tick;
        if (stats.info_frames == 1u || interval < stats.info_interval_min) stats.info_interval_min = interval;
        if (interval > stats.info_interval_max) stats.info_interval_max = interval;
      }
      stats.info_consistent = stats.info_consistent && unpacked;
      last_info_tick = stats.beta_mu_frames;
      ++stats.info_frames;
      if (pending) {
        cur.crc_ok = cur.crc_ok && ok;
        cur.has_info = unpacked;
        cur.info = info;
      }
    }
  }
  close_tick();
}

bool align_offset(const std::vector<canlog::LogRecord>& played,
                  const std::vector<canlog::LogRecord>& live, std::int64_t& offset_us) {
  if (played.empty()) return false;
  const hal::CanFrame& first = played.front().frame;
  for (const canlog::LogRecord& r : live) {
    if (r.frame.id == first.id && r.frame.len == first.len && r.frame.extended == first.extended &&
        std::memcmp(r.frame.data, first.data, first.len) == 0) {
      // The difference of two uint64 times, in unsigned arithmetic; one that
      // an int64 cannot hold (logs 2^63 us apart) cannot be aligned.
      const std::uint64_t a = played.front().time_us;
      const std::uint64_t b = r.time_us;
      const std::uint64_t mag = a >= b ? a - b : b - a;
      if (mag > static_cast<std::uint64_t>(INT64_MAX)) return false;
      offset_us = a >= b ? static_cast<std::int64_t>(mag) : -static_cast<std::int64_t>(mag);
      return true;
    }
  }
  return false;
}

std::string decoded_csv_header() {
  return "t,beta,mu,v,yaw_rate_est,alpha_f,alpha_r,beta_valid,mu_identified,degraded,"
         "tire_saturation,fault_code,crc_ok,mu_lower_bound,mu_uncertainty,cornering_scale,"
         "lower_bound_valid,mu_from_longitudinal,mu_from_lateral,mu_held,complete";
}

std::string decoded_csv_row(const PublishedTick& t, std::int64_t offset_us) {
  // time_us + offset_us exactly, as sign and uint64 magnitude (never through
  // int64 or double: times reach 2^64 us). A sum beyond 2^64 - 1 us prints as
  // that; one before 0 (a frame before the played log began) with a '-'.
  const std::uint64_t off_mag = offset_us < 0 ? 0u - static_cast<std::uint64_t>(offset_us)
                                              : static_cast<std::uint64_t>(offset_us);
  std::string time_text;
  if (offset_us >= 0) {
    const std::uint64_t max = ~std::uint64_t{0};
    time_text = format_time_s(t.time_us > max - off_mag ? max : t.time_us + off_mag);
  } else if (t.time_us >= off_mag) {
    time_text = format_time_s(t.time_us - off_mag);
  } else {
    time_text = "-" + format_time_s(off_mag - t.time_us);
  }
  char buf[256];
  std::snprintf(
      buf, sizeof buf, "%s,%.5g,%.4g,%.5g,%.5g,%.5g,%.5g,%d,%d,%d,%d,%d,%d", time_text.c_str(),
      static_cast<double>(t.beta_mu.body_slip_angle_rad),
      static_cast<double>(t.beta_mu.road_friction),
      static_cast<double>(t.beta_mu.vehicle_speed_mps),
      static_cast<double>(t.observer_state.yaw_rate_estimate_radps),
      static_cast<double>(t.observer_state.front_slip_angle_rad),
      static_cast<double>(t.observer_state.rear_slip_angle_rad),
      t.beta_mu.status.flags.beta_valid ? 1 : 0, t.beta_mu.status.flags.mu_identified ? 1 : 0,
      t.beta_mu.status.flags.degraded ? 1 : 0, t.beta_mu.status.flags.tire_saturation ? 1 : 0,
      t.has_observer_state ? static_cast<int>(t.observer_state.fault_code) : 15, t.crc_ok ? 1 : 0);
  std::string s = buf;
  // FRICTION_DETAIL: empty cells when the tick had none.
  if (t.has_friction_detail) {
    const protocol::FrictionDetailSignals& d = t.friction_detail;
    std::snprintf(buf, sizeof buf, ",%.4g,%.4g,%.4g,%d,%d,%d,%d",
                  static_cast<double>(d.mu_lower_bound), static_cast<double>(d.mu_uncertainty),
                  static_cast<double>(d.cornering_scale), d.status.flags.lower_bound_valid ? 1 : 0,
                  d.status.flags.mu_from_longitudinal ? 1 : 0,
                  d.status.flags.mu_from_lateral ? 1 : 0, d.status.flags.mu_held ? 1 : 0);
    s += buf;
  } else {
    s += ",,,,,,,";
  }
  s += t.complete ? ",1" : ",0";
  return s;
}

}  // namespace betamu::replay
