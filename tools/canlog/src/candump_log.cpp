// candump log files: see ../include/betamu/canlog/candump_log.hpp.
#include "betamu/canlog/candump_log.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace betamu::canlog {
namespace {

constexpr std::uint32_t kErrFlag = 0x20000000u;  // CAN_ERR_FLAG of <linux/can.h>
constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;  // 29-bit identifier
constexpr std::uint32_t kSffMask = 0x7FFu;       // 11-bit identifier
constexpr std::size_t kMaxIfaceLen = 15;         // IFNAMSIZ - 1
constexpr std::size_t kMaxSecDigits = 13;        // (10^13 - 1) s * 10^6 < 2^64 us

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::string printable(char c) {
  if (c >= 0x21 && c <= 0x7E) return std::string("'") + c + "'";
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", static_cast<unsigned>(static_cast<unsigned char>(c)));
  return buf;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

const char kHexUpper[] = "0123456789ABCDEF";

void append_hex(std::string& s, std::uint32_t v, int digits) {
  for (int i = digits - 1; i >= 0; --i) {
    s.push_back(kHexUpper[(v >> (4 * i)) & 0xFu]);
  }
}

void append_decimal(std::string& s, std::uint64_t v, int min_digits) {
  char buf[24];
  int n = 0;
  do {
    buf[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  while (n < min_digits) buf[n++] = '0';
  while (n > 0) s.push_back(buf[--n]);
}

// Parses "(SEC.USEC)" at the start of s; on success removes it from s.
bool parse_timestamp(std::string_view& s, std::uint64_t& time_us, std::string& reason) {
  if (s.empty() || s.front() != '(') {
    reason = "missing timestamp \"(seconds.microseconds)\"";
    return false;
  }
  std::size_t i = 1;
  std::uint64_t sec = 0;
  std::size_t sec_digits = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
    if (++sec_digits > kMaxSecDigits) {
      reason = "timestamp out of range";
      return false;
    }
    sec = sec * 10u + static_cast<std::uint64_t>(s[i] - '0');
    ++i;
  }
  if (sec_digits == 0) {
    reason = "bad timestamp: no seconds";
    return false;
  }
  if (i >= s.size() || s[i] != '.') {
    reason = "bad timestamp: expected '.' after the seconds";
    return false;
  }
  ++i;
  std::uint64_t usec = 0;
  std::size_t usec_digits = 0;
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
    usec = usec * 10u + static_cast<std::uint64_t>(s[i] - '0');
    ++usec_digits;
    ++i;
    if (usec_digits > 6) break;
  }
  if (usec_digits != 6) {
    reason = "bad timestamp: need exactly 6 fractional digits (microseconds)";
    return false;
  }
  if (i >= s.size() || s[i] != ')') {
    reason = "bad timestamp: expected ')'";
    return false;
  }
  time_us = sec * 1000000u + usec;
  s.remove_prefix(i + 1);
  return true;
}

// Removes and returns the next white-space separated token of s (after the
// white space); sets had_space when white space preceded it.
std::string_view next_token(std::string_view& s, bool& had_space) {
  std::size_t i = 0;
  while (i < s.size() && is_space(s[i])) ++i;
  had_space = i > 0;
  std::size_t j = i;
  while (j < s.size() && !is_space(s[j])) ++j;
  std::string_view tok = s.substr(i, j - i);
  s.remove_prefix(j);
  return tok;
}

bool parse_data(std::string_view d, std::size_t max_len, hal::CanFrame& f, std::string& reason) {
  std::size_t i = 0;
  std::size_t n = 0;
  while (i < d.size()) {
    if (d[i] == '.') {
      ++i;
      if (i >= d.size()) {
        reason = "dangling '.' at the end of the data";
        return false;
      }
      if (d[i] == '.') {
        reason = "two '.' separators in a row in the data";
        return false;
      }
    }
    const int hi = hex_value(d[i]);
    if (hi < 0) {
      reason = "bad hex digit " + printable(d[i]) + " in the data";
      return false;
    }
    if (i + 1 >= d.size() || d[i + 1] == '.') {
      reason = "odd number of hex digits in the data";
      return false;
    }
    const int lo = hex_value(d[i + 1]);
    if (lo < 0) {
      reason = "bad hex digit " + printable(d[i + 1]) + " in the data";
      return false;
    }
    if (n >= max_len) {
      reason = "more than " + std::to_string(max_len) + " data bytes";
      return false;
    }
    f.data[n++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2;
  }
  f.len = static_cast<std::uint8_t>(n);
  return true;
}

}  // namespace

bool parse_frame(std::string_view text, hal::CanFrame& frame, bool& error_frame,
                 std::string& reason) {
  hal::CanFrame f{};
  bool err = false;
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos) {
    reason = "missing '#' after the identifier";
    return false;
  }
  if (hash != 3 && hash != 8) {
    reason = "identifier must have 3 hex digits (11-bit) or 8 (29-bit), not " +
             std::to_string(hash);
    return false;
  }
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int v = hex_value(text[i]);
    if (v < 0) {
      reason = "bad hex digit " + printable(text[i]) + " in the identifier";
      return false;
    }
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  if (hash == 3) {
    if (id > kSffMask) {
      reason = "11-bit identifier greater than 0x7FF";
      return false;
    }
  } else if ((id & ~kEffMask) == kErrFlag) {
    err = true;
    id &= kEffMask;
  } else if (id > kEffMask) {
    reason = "29-bit identifier greater than 0x1FFFFFFF";
    return false;
  } else {
    f.extended = true;
  }
  f.id = id;

  std::string_view rest = text.substr(hash + 1);
  if (!rest.empty() && (rest.front() == 'R' || rest.front() == 'r')) {
    if (err) {
      reason = "an error frame cannot be a remote frame";
      return false;
    }
    f.remote = true;
    rest.remove_prefix(1);
    if (!rest.empty()) {
      if (rest.size() != 1 || rest.front() < '0' || rest.front() > '8') {
        reason = "bad remote frame length (one digit 0..8 expected)";
        return false;
      }
      f.len = static_cast<std::uint8_t>(rest.front() - '0');
    }
  } else if (!rest.empty() && rest.front() == '#') {
    if (err) {
      reason = "an error frame cannot be a CAN FD frame";
      return false;
    }
    f.fd = true;
    rest.remove_prefix(1);
    if (rest.empty()) {
      reason = "missing CAN FD flags digit after \"##\"";
      return false;
    }
    const int flags = hex_value(rest.front());
    if (flags < 0) {
      reason = "bad CAN FD flags digit " + printable(rest.front());
      return false;
    }
    f.flags = static_cast<std::uint8_t>(flags);
    rest.remove_prefix(1);
    if (!parse_data(rest, 64, f, reason)) return false;
  } else {
    if (!parse_data(rest, 8, f, reason)) return false;
  }
  frame = f;
  error_frame = err;
  return true;
}

bool parse_line(std::string_view line, LogRecord& out, bool& is_record, std::string& reason) {
  std::string_view s = trim(line);
  if (s.empty() || s.front() == '#') {
    is_record = false;
    return true;
  }
  LogRecord r;
  if (!parse_timestamp(s, r.time_us, reason)) return false;
  bool had_space = false;
  const std::string_view iface = next_token(s, had_space);
  if (!iface.empty() && !had_space) {
    reason = "expected white space after the timestamp";
    return false;
  }
  if (iface.empty()) {
    reason = "truncated line: missing interface and frame";
    return false;
  }
  const std::string_view frame = next_token(s, had_space);
  if (frame.empty()) {
    if (iface.find('#') != std::string_view::npos) {
      reason = "missing interface name before the frame";
    } else {
      reason = "truncated line: missing frame after the interface";
    }
    return false;
  }
  if (iface.size() > kMaxIfaceLen) {
    reason = "interface name longer than 15 characters";
    return false;
  }
  for (char c : iface) {
    if (c == '#' || c == '(' || c == ')' || c < 0x21 || c > 0x7E) {
      reason = "bad character " + printable(c) + " in the interface name";
      return false;
    }
  }
  // Optional direction, as python-can's log writer and can-utils' asc2log
  // write it: " R" (received) or " T" (transmitted).
  std::string_view junk = next_token(s, had_space);
  if (junk == "R" || junk == "T") {
    r.direction = junk.front();
    junk = next_token(s, had_space);
  }
  if (!junk.empty()) {
    reason = "trailing junk after the frame";
    return false;
  }
  if (!parse_frame(frame, r.frame, r.error_frame, reason)) return false;
  r.iface.assign(iface.data(), iface.size());
  out = std::move(r);
  is_record = true;
  return true;
}

std::string format_frame(const hal::CanFrame& f, bool error_frame) {
  std::string s;
  s.reserve(16 + 3 * 64);
  if (error_frame) {
    append_hex(s, (f.id & kEffMask) | kErrFlag, 8);
  } else if (f.extended) {
    append_hex(s, f.id & kEffMask, 8);
  } else {
    append_hex(s, f.id & kSffMask, 3);
  }
  s.push_back('#');
  if (f.remote && !f.fd) {
    s.push_back('R');
    if (f.len != 0 && f.len <= 8) s.push_back(static_cast<char>('0' + f.len));
    return s;
  }
  std::size_t len = f.len;
  if (f.fd) {
    s.push_back('#');
    s.push_back(kHexUpper[f.flags & 0xFu]);
    if (len > 64) len = 64;
  } else if (len > 8) {
    len = 8;
  }
  for (std::size_t i = 0; i < len; ++i) append_hex(s, f.data[i], 2);
  return s;
}

std::string format_line(const LogRecord& r) {
  std::string s;
  s.reserve(64);
  s.push_back('(');
  append_decimal(s, r.time_us / 1000000u, 10);
  s.push_back('.');
  append_decimal(s, r.time_us % 1000000u, 6);
  s += ") ";
  s += r.iface;
  s.push_back(' ');
  s += format_frame(r.frame, r.error_frame);
  return s;
}

bool read_log(const std::string& path, std::vector<LogRecord>& out, std::string& error) {
  out.clear();
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  std::string line;
  std::string reason;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    LogRecord r;
    bool is_record = false;
    if (!parse_line(line, r, is_record, reason)) {
      error = path + ":" + std::to_string(line_no) + ": " + reason;
      out.clear();
      return false;
    }
    if (is_record) out.push_back(std::move(r));
  }
  if (in.bad()) {
    error = path + ": read error";
    out.clear();
    return false;
  }
  return true;
}

bool write_log(const std::string& path, const std::vector<LogRecord>& records,
               std::string& error) {
  std::ofstream o(path, std::ios::binary | std::ios::trunc);
  if (!o) {
    error = path + ": cannot open for writing: " + std::strerror(errno);
    return false;
  }
  for (const LogRecord& r : records) {
    o << format_line(r) << '\n';
  }
  o.flush();
  if (!o) {
    error = path + ": write error";
    return false;
  }
  o.close();
  if (o.fail()) {
    error = path + ": write error";
    return false;
  }
  return true;
}

}  // namespace betamu::canlog
