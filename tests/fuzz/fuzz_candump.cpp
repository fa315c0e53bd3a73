// Fuzz target: the candump log reader (tools/canlog, betamu::canlog::parse_line).
// The input is log text, split at '\n' as read_log does. Invariants:
// - no crash, no undefined behaviour, no leak (ASan/UBSan/LSan);
// - a malformed line gives a non-empty reason, a blank or comment line no record;
// - every record is well-formed: 11-bit id <= 0x7FF, 29-bit id <= 0x1FFFFFFF,
//   len <= 8 (classic) or 64 (FD), remote frames classic with len <= 8, an
//   interface name of 1..15 characters, an error frame never extended;
// - the grammar's fast path gives what its general parser gives;
// - round trip: format_line(record) parses back to the same record, and
//   format_frame / parse_frame agree with it (the writer and the reader are
//   each other's inverse on everything the reader accepts).
#include <string>
#include <string_view>

#include "betamu/canlog/candump_log.hpp"
#include "fuzz_support.hpp"

using betamu::canlog::LogRecord;
using betamu::hal::CanFrame;

namespace {

bool same_frame(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.len != b.len || a.extended != b.extended || a.remote != b.remote ||
      a.fd != b.fd || a.flags != b.flags)
    return false;
  if (a.remote) return true;  // a remote frame carries no data
  return std::memcmp(a.data, b.data, a.len) == 0;
}

/// The grammar's fast path (the lines betamu and candump -L write) agrees
/// with its general parser: whatever parse_line_fast accepts, the general
/// parser accepts with the same fields.
void check_fast_path(std::string_view line) {
  namespace candump = betamu::candump;
  if (line.size() > 0xFFFFFFFFu) return;
  const auto n = static_cast<std::uint32_t>(line.size());
  candump::Line fast;
  if (!candump::detail::parse_line_fast(line.data(), n, fast)) return;
  candump::Line general;
  FUZZ_CHECK(candump::parse_line_general(line.data(), n, general) == candump::Status::Record,
             "fast path accepts a line the general parser does not");
  FUZZ_CHECK(fast.time_us == general.time_us && fast.iface == general.iface &&
                 fast.iface_len == general.iface_len && fast.direction == general.direction &&
                 fast.error_frame == general.error_frame,
             "fast path: other time, interface, direction or error flag");
  const CanFrame& a = fast.frame;
  const CanFrame& b = general.frame;
  FUZZ_CHECK(a.id == b.id && a.len == b.len && a.extended == b.extended && a.remote == b.remote &&
                 a.fd == b.fd && a.flags == b.flags && std::memcmp(a.data, b.data, sizeof a.data) == 0,
             "fast path: other frame");
}

void check_line(std::string_view line) {
  check_fast_path(line);
  LogRecord r;
  bool is_record = false;
  std::string reason;
  if (!betamu::canlog::parse_line(line, r, is_record, reason)) {
    FUZZ_CHECK(!reason.empty(), "malformed line without a reason");
    return;
  }
  if (!is_record) return;
  const CanFrame& f = r.frame;
  FUZZ_CHECK(f.extended ? f.id <= 0x1FFFFFFFu : f.id <= 0x7FFu || r.error_frame, "id 0x%X", f.id);
  FUZZ_CHECK(f.len <= (f.fd ? 64u : 8u), "len %u", f.len);
  FUZZ_CHECK(!(f.remote && f.fd), "remote FD frame");
  FUZZ_CHECK(!(r.error_frame && f.extended), "extended error frame");
  FUZZ_CHECK(!r.iface.empty() && r.iface.size() <= 15u, "iface length %zu", r.iface.size());

  const std::string text = betamu::canlog::format_line(r);
  LogRecord back;
  bool back_is_record = false;
  std::string back_reason;
  FUZZ_CHECK(betamu::canlog::parse_line(text, back, back_is_record, back_reason),
             "formatted line does not parse: \"%s\": %s", text.c_str(), back_reason.c_str());
  FUZZ_CHECK(back_is_record, "formatted line is no record: \"%s\"", text.c_str());
  FUZZ_CHECK(back.time_us == r.time_us, "time %llu -> %llu",
             static_cast<unsigned long long>(r.time_us),
             static_cast<unsigned long long>(back.time_us));
  FUZZ_CHECK(back.iface == r.iface, "iface \"%s\" -> \"%s\"", r.iface.c_str(), back.iface.c_str());
  FUZZ_CHECK(back.error_frame == r.error_frame, "error flag");
  FUZZ_CHECK(same_frame(back.frame, r.frame), "frame changed: \"%s\"", text.c_str());

  const std::string ftext = betamu::canlog::format_frame(r.frame, r.error_frame);
  CanFrame f2;
  bool err2 = false;
  std::string reason2;
  FUZZ_CHECK(betamu::canlog::parse_frame(ftext, f2, err2, reason2), "frame \"%s\": %s",
             ftext.c_str(), reason2.c_str());
  FUZZ_CHECK(err2 == r.error_frame && same_frame(f2, r.frame), "frame round trip \"%s\"",
             ftext.c_str());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    check_line(text.substr(start, end - start));
    start = end + 1;
  }
  return 0;
}
