// Reading the CAN logs other tools write: see ../include/betamu/canlog/log_reader.hpp.
#include "betamu/canlog/log_reader.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

namespace betamu::canlog {
namespace {

constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;  // 29-bit identifier
constexpr std::uint32_t kSffMask = 0x7FFu;       // 11-bit identifier

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

/// The next white-space separated token of s (removed from s).
std::string_view token(std::string_view& s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  std::size_t n = 0;
  while (n < s.size() && !is_space(s[n])) ++n;
  const std::string_view t = s.substr(0, n);
  s.remove_prefix(n);
  return t;
}

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && s.substr(0, prefix.size()) == prefix;
}

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// An unsigned number in base 16 or 10 (no sign, no prefix), below `limit`.
bool parse_number(std::string_view s, bool hex, std::uint64_t limit, std::uint64_t& v) {
  if (s.empty() || s.size() > 16) return false;
  v = 0;
  for (char c : s) {
    int d = -1;
    if (c >= '0' && c <= '9') d = c - '0';
    if (hex && c >= 'A' && c <= 'F') d = c - 'A' + 10;
    if (hex && c >= 'a' && c <= 'f') d = c - 'a' + 10;
    if (d < 0) return false;
    v = v * (hex ? 16u : 10u) + static_cast<std::uint64_t>(d);
    if (v > limit) return false;
  }
  return true;
}

/// "12.345678" seconds -> us, digits only (never through a float); more than
/// six decimals are truncated, fewer are padded.
bool parse_seconds(std::string_view s, std::uint64_t& us) {
  const std::size_t dot = s.find('.');
  const std::string_view sec = dot == std::string_view::npos ? s : s.substr(0, dot);
  const std::string_view frac = dot == std::string_view::npos ? std::string_view{} : s.substr(dot + 1);
  if (!all_digits(sec) || sec.size() > 12) return false;
  if (dot != std::string_view::npos && !all_digits(frac)) return false;
  std::uint64_t v = 0;
  for (char c : sec) v = v * 10u + static_cast<std::uint64_t>(c - '0');
  std::uint64_t f = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    f = f * 10u + (i < frac.size() ? static_cast<std::uint64_t>(frac[i] - '0') : 0u);
  }
  us = v * 1000000u + f;
  return true;
}

/// gzip (one or more members) -> text.
bool gunzip(const std::string& in, std::string& out) {
  out.clear();
  z_stream z{};
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) return false;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  char buf[65536];
  int rc = Z_OK;
  for (;;) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(buf, sizeof buf - z.avail_out);
    if (rc == Z_STREAM_END) {
      if (z.avail_in == 0) break;
      if (inflateReset(&z) != Z_OK) break;  // a further gzip member follows
      continue;
    }
    if (rc != Z_OK) break;
    if (z.avail_in == 0 && z.avail_out != 0) break;  // truncated input
  }
  inflateEnd(&z);
  return rc == Z_STREAM_END;
}

bool read_all(const std::string& path, std::string& data, std::string& error) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    if (std::cin.bad()) {
      error = "<stdin>: read error";
      return false;
    }
    data = ss.str();
    return true;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  data.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (in.bad()) {
    error = path + ": read error";
    return false;
  }
  return true;
}

}  // namespace

std::string asc_channel_name(std::string_view channel) { return "ch" + std::string(channel); }

bool parse_asc_line(std::string_view line, bool hex, bool relative, std::uint64_t& last_us,
                    LogRecord& out, bool& is_record, bool& other_event, std::string& reason) {
  is_record = false;
  other_event = false;
  std::string_view s = trim(line);
  const std::string_view t0 = token(s);
  std::uint64_t t_us = 0;
  if (t0.empty() || !parse_seconds(t0, t_us)) {
    return true;  // header, trigger block, comment: not an event
  }
  const std::string_view chan = token(s);
  if (chan == "Start") return true;  // "Start of measurement"
  const std::uint64_t time_us = relative ? last_us + t_us : t_us;
  last_us = time_us;
  LogRecord r;
  r.time_us = time_us;
  if (chan == "CANFD") {
    // "<t> CANFD <ch> Rx|Tx <id> ...": kept as an FD record (skipped and
    // counted by the replay); the payload is not needed.
    const std::string_view ch = token(s);
    const std::string_view dir = token(s);
    std::string_view id = token(s);
    if (!all_digits(ch) || (dir != "Rx" && dir != "Tx")) {
      reason = "bad CAN FD event";
      return false;
    }
    const bool ext = !id.empty() && (id.back() == 'x' || id.back() == 'X');
    if (ext) id.remove_suffix(1);
    std::uint64_t v = 0;
    if (!parse_number(id, hex, ext ? kEffMask : kSffMask, v)) {
      reason = "bad CAN FD identifier";
      return false;
    }
    r.iface = asc_channel_name(ch);
    r.direction = dir == "Rx" ? 'R' : 'T';
    r.frame.id = static_cast<std::uint32_t>(v);
    r.frame.extended = ext;
    r.frame.fd = true;
    out = std::move(r);
    is_record = true;
    return true;
  }
  if (!all_digits(chan)) {
    other_event = true;  // e.g. "<t> Statistic: ...", "<t> SV: ..."
    return true;
  }
  r.iface = asc_channel_name(chan);
  std::string_view id = token(s);
  if (id == "ErrorFrame") {
    r.error_frame = true;
    out = std::move(r);
    is_record = true;
    return true;
  }
  const std::string_view dir = token(s);
  if (dir != "Rx" && dir != "Tx") {
    other_event = true;  // a channel event that is not a frame (e.g. a status line)
    return true;
  }
  r.direction = dir == "Rx" ? 'R' : 'T';
  const bool ext = !id.empty() && (id.back() == 'x' || id.back() == 'X');
  if (ext) id.remove_suffix(1);
  std::uint64_t v = 0;
  if (!parse_number(id, hex, ext ? kEffMask : kSffMask, v)) {
    reason = "bad identifier \"" + std::string(id) + "\"";
    return false;
  }
  r.frame.id = static_cast<std::uint32_t>(v);
  r.frame.extended = ext;
  const std::string_view kind = token(s);
  if (kind != "d" && kind != "r") {
    reason = "expected 'd' or 'r' after the direction";
    return false;
  }
  const std::string_view dlc_text = token(s);
  std::uint64_t dlc = 0;
  if (!dlc_text.empty() && !parse_number(dlc_text, true, 8, dlc)) {
    reason = "bad DLC \"" + std::string(dlc_text) + "\" (0..8 expected)";
    return false;
  }
  if (kind == "r") {
    r.frame.remote = true;
    r.frame.len = static_cast<std::uint8_t>(dlc);
  } else {
    if (dlc_text.empty()) {
      reason = "missing DLC";
      return false;
    }
    r.frame.len = static_cast<std::uint8_t>(dlc);
    for (std::uint64_t i = 0; i < dlc; ++i) {
      std::uint64_t b = 0;
      const std::string_view byte = token(s);
      if (!parse_number(byte, hex, 0xFF, b)) {
        reason = byte.empty() ? "fewer data bytes than the DLC" : "bad data byte \"" + std::string(byte) + "\"";
        return false;
      }
      r.frame.data[i] = static_cast<std::uint8_t>(b);
    }
    // Anything after the data (Vector's "Length = ... BitCount = ...",
    // python-can's flags) is informational.
  }
  out = std::move(r);
  is_record = true;
  return true;
}

bool read_any_log(const std::string& path, const LogReadOptions& options,
                  std::vector<LogRecord>& out, LogReadInfo& info, std::string& error) {
  out.clear();
  info = LogReadInfo{};
  const std::string name = path == "-" ? std::string("<stdin>") : path;
  std::string data;
  if (!read_all(path, data, error)) return false;
  if (data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1Fu &&
      static_cast<unsigned char>(data[1]) == 0x8Bu) {
    std::string text;
    if (!gunzip(data, text)) {
      error = name + ": bad or truncated gzip data";
      return false;
    }
    data.swap(text);
    info.gzip = true;
  }
  if (starts_with(data, "LOGG")) {
    error = name +
            ": BLF (Vector binary logging format) is not supported; convert it to a candump log "
            "with python3-can (Debian package python3-can): python3 -m can.logconvert " +
            (path == "-" ? std::string("IN.blf") : path) + " OUT.log";
    return false;
  }
  // The format from the first non-blank line: an ASC file starts with its
  // header ("date ...", "base ...") or a "//" comment.
  std::string_view rest(data);
  {
    std::string_view probe = rest;
    while (!probe.empty()) {
      const std::size_t nl = probe.find('\n');
      const std::string_view l = trim(probe.substr(0, nl));
      if (!l.empty()) {
        if (starts_with(l, "date ") || starts_with(l, "base ") || starts_with(l, "//")) {
          info.format = LogFormat::Asc;
        }
        break;
      }
      if (nl == std::string_view::npos) break;
      probe.remove_prefix(nl + 1);
    }
  }
  bool hex = true;
  bool relative = false;
  std::uint64_t last_us = 0;
  std::size_t line_no = 0;
  std::string reason;
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    const std::string_view line = rest.substr(0, nl);
    rest.remove_prefix(nl == std::string_view::npos ? rest.size() : nl + 1);
    ++line_no;
    LogRecord r;
    bool is_record = false;
    bool ok = true;
    if (info.format == LogFormat::Candump) {
      ok = parse_line(line, r, is_record, reason);
    } else {
      const std::string_view l = trim(line);
      if (starts_with(l, "base ")) {
        std::string_view h = l;
        token(h);
        const std::string_view b = token(h);
        token(h);  // "timestamps"
        const std::string_view ts = token(h);
        if ((b != "hex" && b != "dec") || (ts != "absolute" && ts != "relative")) {
          error = name + ":" + std::to_string(line_no) +
                  ": expected \"base hex|dec timestamps absolute|relative\"";
          out.clear();
          return false;
        }
        hex = b == "hex";
        relative = ts == "relative";
        continue;
      }
      bool other = false;
      ok = parse_asc_line(line, hex, relative, last_us, r, is_record, other, reason);
      if (other) ++info.other_events;
    }
    if (!ok) {
      error = name + ":" + std::to_string(line_no) + ": " + reason;
      out.clear();
      return false;
    }
    if (!is_record) continue;
    if (std::find(info.interfaces.begin(), info.interfaces.end(), r.iface) == info.interfaces.end()) {
      info.interfaces.push_back(r.iface);
    }
    if (!options.interface.empty() && r.iface != options.interface) {
      ++info.other_interfaces;
      continue;
    }
    out.push_back(std::move(r));
  }
  std::string list;
  for (const std::string& i : info.interfaces) list += (list.empty() ? "" : ", ") + i;
  if (options.interface.empty() && info.interfaces.size() > 1) {
    error = name + ": frames of " + std::to_string(info.interfaces.size()) + " interfaces (" + list +
            "); select one with --interface NAME";
    out.clear();
    return false;
  }
  if (!options.interface.empty() && out.empty() && !info.interfaces.empty()) {
    error = name + ": no frames on interface " + options.interface + " (the log has " + list + ")";
    return false;
  }
  return true;
}

}  // namespace betamu::canlog
