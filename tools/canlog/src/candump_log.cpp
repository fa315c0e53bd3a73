// candump log files: see ../include/betamu/canlog/candump_log.hpp.
#include "betamu/canlog/candump_log.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "betamu/candump/candump_line.hpp"

namespace betamu::canlog {
namespace {

std::string printable(char c) {
  if (c >= 0x21 && c <= 0x7E) return std::string("'") + c + "'";
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", static_cast<unsigned>(static_cast<unsigned char>(c)));
  return buf;
}

std::uint32_t length_of(std::string_view s) {
  // A line longer than 4 GiB is cut there (the grammar's lengths are 32-bit);
  // no frame line is longer than a few hundred characters.
  return s.size() > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(s.size());
}

}  // namespace

std::string reason_of(candump::Status st, const candump::Line& l) {
  using candump::Status;
  switch (st) {
    case Status::Record:
    case Status::Blank: return "";
    case Status::MissingTimestamp: return "missing timestamp \"(seconds.microseconds)\"";
    case Status::TimestampRange: return "timestamp out of range";
    case Status::NoSeconds: return "bad timestamp: no seconds";
    case Status::ExpectedDot: return "bad timestamp: expected '.' after the seconds";
    case Status::MicrosDigits: return "bad timestamp: need exactly 6 fractional digits (microseconds)";
    case Status::ExpectedParen: return "bad timestamp: expected ')'";
    case Status::ExpectedSpace: return "expected white space after the timestamp";
    case Status::NoInterface: return "truncated line: missing interface and frame";
    case Status::NoInterfaceName: return "missing interface name before the frame";
    case Status::NoFrame: return "truncated line: missing frame after the interface";
    case Status::InterfaceTooLong: return "interface name longer than 15 characters";
    case Status::InterfaceChar: return "bad character " + printable(l.bad_char) + " in the interface name";
    case Status::TrailingJunk: return "trailing junk after the frame";
    case Status::MissingHash: return "missing '#' after the identifier";
    case Status::IdDigits:
      return "identifier must have 3 hex digits (11-bit) or 8 (29-bit), not " + std::to_string(l.detail);
    case Status::IdHexDigit: return "bad hex digit " + printable(l.bad_char) + " in the identifier";
    case Status::StdIdRange: return "11-bit identifier greater than 0x7FF";
    case Status::ExtIdRange: return "29-bit identifier greater than 0x1FFFFFFF";
    case Status::ErrorRemote: return "an error frame cannot be a remote frame";
    case Status::RemoteLength: return "bad remote frame length (one digit 0..8 expected)";
    case Status::ErrorFd: return "an error frame cannot be a CAN FD frame";
    case Status::FdFlagsMissing: return "missing CAN FD flags digit after \"##\"";
    case Status::FdFlagsDigit: return "bad CAN FD flags digit " + printable(l.bad_char);
    case Status::DataDanglingDot: return "dangling '.' at the end of the data";
    case Status::DataDoubleDot: return "two '.' separators in a row in the data";
    case Status::DataHexDigit: return "bad hex digit " + printable(l.bad_char) + " in the data";
    case Status::DataOddDigits: return "odd number of hex digits in the data";
    case Status::DataTooLong: return "more than " + std::to_string(l.detail) + " data bytes";
  }
  return "malformed line";
}

bool parse_frame(std::string_view text, hal::CanFrame& frame, bool& error_frame,
                 std::string& reason) {
  candump::Line l;
  const candump::Status st = candump::parse_frame(text.data(), length_of(text), l);
  if (st != candump::Status::Record) {
    reason = reason_of(st, l);
    return false;
  }
  frame = l.frame;
  error_frame = l.error_frame;
  return true;
}

bool parse_line(std::string_view line, LogRecord& out, bool& is_record, std::string& reason) {
  candump::Line l;
  const candump::Status st = candump::parse_line(line.data(), length_of(line), l);
  if (st == candump::Status::Blank) {
    is_record = false;
    return true;
  }
  if (st != candump::Status::Record) {
    reason = reason_of(st, l);
    return false;
  }
  out.time_us = l.time_us;
  out.iface.assign(l.iface, l.iface_len);
  out.frame = l.frame;
  out.direction = l.direction;
  out.error_frame = l.error_frame;
  is_record = true;
  return true;
}

std::string format_frame(const hal::CanFrame& f, bool error_frame) {
  char buf[candump::kMaxFormattedLine];
  const std::uint32_t n = candump::format_frame(f, error_frame, buf, sizeof buf);
  return std::string(buf, n < sizeof buf ? n : sizeof buf);
}

std::string format_line(const LogRecord& r) {
  char buf[candump::kMaxFormattedLine];
  const std::uint32_t n =
      candump::format_line(r.time_us, r.iface.data(), length_of(r.iface), r.frame, r.error_frame, buf, sizeof buf);
  if (n <= sizeof buf) return std::string(buf, n);
  // An interface name longer than 15 characters (written as given).
  std::string s(n, '\0');
  candump::format_line(r.time_us, r.iface.data(), length_of(r.iface), r.frame, r.error_frame, s.data(),
                       static_cast<std::uint32_t>(s.size()));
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
