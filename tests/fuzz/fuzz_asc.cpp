// Fuzz target: the Vector ASC reader and the streaming record iterator
// (tools/canlog, betamu::canlog::LogReader, the reader betamu-replay runs).
// The first byte chooses the header put before the rest of the input: none
// (the input as it is: candump, ASC with its own header, gzip, BLF, anything),
// or "date ...\nbase hex|dec  timestamps absolute|relative\n" (ASC). Invariants:
// - no crash, no undefined behaviour, no leak (ASan/UBSan/LSan);
// - an error names the input ("fuzz.asc:LINE: reason" with LINE within the
//   text, or "fuzz.asc: reason"), and no record follows it;
// - every record is well-formed: 11-bit id <= 0x7FF, 29-bit <= 0x1FFFFFFF,
//   len <= 8 (classic) or 64 (FD), no remote FD frame, no extended error
//   frame; an ASC record's interface is "ch" and the channel's digits, its
//   direction 'R' or 'T' (error events: none); with relative timestamps (and
//   no "base" line in the input after the chosen header) the times never decrease;
// - rewind() gives the same records again, field by field (the replay reads
//   every log twice: a checking pass, then the replay);
// - a candump text gives the records canlog::parse_line gives line by line
//   (the streaming line splitter against a plain split at '\n').
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "betamu/canlog/candump_log.hpp"
#include "betamu/canlog/log_reader.hpp"
#include "fuzz_support.hpp"

using betamu::canlog::LogReader;
using betamu::canlog::RecordView;

namespace {

struct Rec {
  std::uint64_t time_us;
  std::string iface;
  betamu::hal::CanFrame frame;
  char direction;
  bool error_frame;
};

bool same_frame(const betamu::hal::CanFrame& a, const betamu::hal::CanFrame& b) {
  if (a.id != b.id || a.len != b.len || a.extended != b.extended || a.remote != b.remote ||
      a.fd != b.fd || a.flags != b.flags)
    return false;
  return std::memcmp(a.data, b.data, sizeof a.data) == 0;
}

bool same(const Rec& a, const Rec& b) {
  return a.time_us == b.time_us && a.iface == b.iface && same_frame(a.frame, b.frame) &&
         a.direction == b.direction && a.error_frame == b.error_frame;
}

/// Every record of one pass; false (error set) when the reader stopped on an error.
bool read_all(LogReader& r, std::vector<Rec>& out, std::string& error) {
  out.clear();
  RecordView v;
  while (r.next(v)) {
    out.push_back(Rec{v.time_us, std::string(v.iface), v.frame, v.direction, v.error_frame});
    if (out.size() > 100000u) break;  // bounded by the input's size anyway
  }
  error = r.error();
  if (!error.empty()) {
    FUZZ_CHECK(!r.next(v), "a record after the error \"%s\"", error.c_str());
  }
  return error.empty();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const unsigned mode = data[0] % 5u;
  std::string text;
  bool relative = false;
  if (mode > 0) {
    const bool hex = (mode & 1u) != 0u;
    relative = mode >= 3u;
    text = std::string("date Fri Dec 18 03:58:28.079 PM 2026\nbase ") + (hex ? "hex" : "dec") +
           "  timestamps " + (relative ? "relative" : "absolute") + "\n";
  }
  const std::string_view body(reinterpret_cast<const char*>(data + 1), size - 1);
  // A "base" line of the input's own changes the header's rule for what follows.
  if (body.find("base") != std::string_view::npos) relative = false;
  text.append(body);
  std::size_t lines = 1;
  for (char c : text) lines += c == '\n';

  LogReader reader;
  betamu::canlog::LogReadOptions opt;
  opt.interface = "";
  if (!reader.open_memory(text, "fuzz.asc", opt)) {
    FUZZ_CHECK(reader.error().rfind("fuzz.asc: ", 0) == 0, "open error \"%s\"", reader.error().c_str());
    return 0;
  }
  std::vector<Rec> first;
  std::string error;
  const bool ok = read_all(reader, first, error);
  if (!ok) {
    FUZZ_CHECK(error.rfind("fuzz.asc:", 0) == 0, "error without the name: \"%s\"", error.c_str());
    const std::string rest = error.substr(9);
    if (!rest.empty() && rest[0] != ' ') {
      const unsigned long line = std::strtoul(rest.c_str(), nullptr, 10);
      FUZZ_CHECK(line >= 1 && line <= lines, "line %lu of %zu: \"%s\"", line, lines, error.c_str());
    }
  }
  const bool asc = reader.info().format == betamu::canlog::LogFormat::Asc;
  FUZZ_CHECK(mode == 0 || asc, "an ASC header read as candump");
  std::uint64_t last = 0;
  for (const Rec& r : first) {
    const auto& f = r.frame;
    FUZZ_CHECK(f.extended ? f.id <= 0x1FFFFFFFu : f.id <= 0x7FFu || r.error_frame, "id 0x%X", f.id);
    FUZZ_CHECK(f.len <= (f.fd ? 64u : 8u), "len %u", f.len);
    FUZZ_CHECK(!(f.remote && f.fd), "remote FD frame");
    FUZZ_CHECK(!(r.error_frame && f.extended), "extended error frame");
    if (asc) {
      FUZZ_CHECK(r.iface.size() > 2 && r.iface.compare(0, 2, "ch") == 0, "ASC iface \"%s\"", r.iface.c_str());
      for (std::size_t i = 2; i < r.iface.size(); ++i) {
        FUZZ_CHECK(r.iface[i] >= '0' && r.iface[i] <= '9', "ASC iface \"%s\"", r.iface.c_str());
      }
      FUZZ_CHECK(r.error_frame ? r.direction == '\0' : (r.direction == 'R' || r.direction == 'T'),
                 "direction %d", r.direction);
      FUZZ_CHECK(f.len <= 8u, "ASC len %u", f.len);
      if (relative) FUZZ_CHECK(r.time_us >= last, "relative time went back");
      last = r.time_us;
    } else {
      FUZZ_CHECK(!r.iface.empty() && r.iface.size() <= 15u, "iface length %zu", r.iface.size());
    }
  }

  // The second pass is the first.
  FUZZ_CHECK(reader.rewind(), "rewind: %s", reader.error().c_str());
  std::vector<Rec> second;
  std::string error2;
  read_all(reader, second, error2);
  FUZZ_CHECK(error2 == error, "second pass error \"%s\" vs \"%s\"", error2.c_str(), error.c_str());
  FUZZ_CHECK(second.size() == first.size(), "second pass %zu records vs %zu", second.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i) FUZZ_CHECK(same(first[i], second[i]), "record %zu differs", i);

  // candump: the same records as parse_line on a plain split.
  if (!asc && !reader.info().gzip && (text.size() < 4 || text.compare(0, 4, "LOGG") != 0)) {
    std::vector<Rec> plain;
    bool plain_ok = true;
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      betamu::canlog::LogRecord lr;
      bool is_record = false;
      std::string reason;
      if (!betamu::canlog::parse_line(std::string_view(text).substr(start, end - start), lr, is_record, reason)) {
        plain_ok = false;
        break;
      }
      if (is_record) plain.push_back(Rec{lr.time_us, lr.iface, lr.frame, lr.direction, lr.error_frame});
      start = end + 1;
    }
    // The reader also applies the one-interface rule at the end.
    if (plain_ok && ok) {
      FUZZ_CHECK(plain.size() == first.size(), "%zu records vs %zu by lines", first.size(), plain.size());
      for (std::size_t i = 0; i < first.size(); ++i) FUZZ_CHECK(same(first[i], plain[i]), "record %zu", i);
    }
    if (!plain_ok) FUZZ_CHECK(!ok, "the reader accepted a line parse_line refuses");
  }
  return 0;
}
