// Tests of tools/canlog's candump log reader and writer: a table of good and
// bad lines, the exact text can-utils writes, round trips, read_log's
// "FILE:LINE: reason" messages, and can-utils' own parser (log2asc) reading
// what write_log writes.
#include "betamu/canlog/candump_log.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <vector>

#include <CppUTest/TestHarness.h>

using betamu::canlog::format_frame;
using betamu::canlog::format_line;
using betamu::canlog::LogRecord;
using betamu::canlog::parse_frame;
using betamu::canlog::parse_line;
using betamu::canlog::read_log;
using betamu::canlog::write_log;
using betamu::hal::CanFrame;

namespace {

std::string tmp_path(const std::string& name) {
  const std::string dir = std::string(BETAMU_BINARY_DIR) + "/tests/tmp-canlog";
  ::mkdir(dir.c_str(), 0755);
  return dir + "/" + name;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream o(path, std::ios::binary | std::ios::trunc);
  o << text;
}

LogRecord parse_ok(const std::string& line) {
  LogRecord r;
  bool is_record = false;
  std::string reason;
  if (!parse_line(line, r, is_record, reason)) {
    FAIL(("rejected a good line: " + line + " (" + reason + ")").c_str());
  }
  CHECK_TRUE(is_record);
  return r;
}

std::string parse_bad(const std::string& line) {
  LogRecord r;
  r.iface = "untouched";
  bool is_record = false;
  std::string reason;
  if (parse_line(line, r, is_record, reason)) {
    FAIL(("accepted a bad line: " + line).c_str());
  }
  CHECK(!reason.empty());
  STRCMP_EQUAL("untouched", r.iface.c_str());  // out is left alone
  return reason;
}

void check_data(const CanFrame& f, std::initializer_list<int> bytes) {
  UNSIGNED_LONGS_EQUAL(bytes.size(), f.len);
  int i = 0;
  for (int b : bytes) {
    UNSIGNED_LONGS_EQUAL(b, f.data[i]);
    ++i;
  }
}

}  // namespace

TEST_GROUP(candump_parse){};

TEST(candump_parse, classic_11bit_with_8_bytes) {
  const LogRecord r = parse_ok("(1700000000.123456) vcan0 123#1122334455667788");
  // Integer parse: 1700000000.123456 s is not representable exactly in a double's
  // microsecond arithmetic everywhere; the value must be exact.
  CHECK(r.time_us == 1700000000123456ull);
  STRCMP_EQUAL("vcan0", r.iface.c_str());
  UNSIGNED_LONGS_EQUAL(0x123u, r.frame.id);
  CHECK_FALSE(r.frame.extended);
  CHECK_FALSE(r.frame.remote);
  CHECK_FALSE(r.frame.fd);
  CHECK_FALSE(r.error_frame);
  check_data(r.frame, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88});
}

TEST(candump_parse, empty_data) {
  const LogRecord r = parse_ok("(0000000001.000000) vcan0 123#");
  CHECK(r.time_us == 1000000ull);
  UNSIGNED_LONGS_EQUAL(0x123u, r.frame.id);
  UNSIGNED_LONGS_EQUAL(0u, r.frame.len);
  CHECK_FALSE(r.frame.remote);
}

TEST(candump_parse, remote_frames) {
  LogRecord r = parse_ok("(0000000001.000000) vcan0 123#R");
  CHECK_TRUE(r.frame.remote);
  UNSIGNED_LONGS_EQUAL(0u, r.frame.len);
  r = parse_ok("(0000000001.000000) vcan0 123#R5");
  CHECK_TRUE(r.frame.remote);
  UNSIGNED_LONGS_EQUAL(5u, r.frame.len);
  r = parse_ok("(0000000001.000000) vcan0 1234ABCD#r8");
  CHECK_TRUE(r.frame.remote);
  CHECK_TRUE(r.frame.extended);
  UNSIGNED_LONGS_EQUAL(8u, r.frame.len);
}

TEST(candump_parse, extended_29bit) {
  const LogRecord r = parse_ok("(1700000000.000001) can1 1F334455#1122334455667788");
  CHECK(r.time_us == 1700000000000001ull);
  STRCMP_EQUAL("can1", r.iface.c_str());
  UNSIGNED_LONGS_EQUAL(0x1F334455u, r.frame.id);
  CHECK_TRUE(r.frame.extended);
  CHECK_FALSE(r.error_frame);
  check_data(r.frame, {0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77, 0x88});
  // An 8-digit id below 0x800 is still an extended frame.
  const LogRecord r2 = parse_ok("(1.000000) vcan0 00000123#");
  CHECK_TRUE(r2.frame.extended);
  UNSIGNED_LONGS_EQUAL(0x123u, r2.frame.id);
}

TEST(candump_parse, dot_separators_and_lower_case) {
  LogRecord r = parse_ok("(0000000001.000000) vcan0 123#11.22.33");
  check_data(r.frame, {0x11, 0x22, 0x33});
  r = parse_ok("(0000000001.000000) vcan0 7ff#de.ad.Be.eF");
  UNSIGNED_LONGS_EQUAL(0x7FFu, r.frame.id);
  check_data(r.frame, {0xDE, 0xAD, 0xBE, 0xEF});
}

TEST(candump_parse, can_fd) {
  LogRecord r = parse_ok("(0000000001.000000) vcan0 123##1112233");
  CHECK_TRUE(r.frame.fd);
  UNSIGNED_LONGS_EQUAL(1u, r.frame.flags);  // BRS
  check_data(r.frame, {0x11, 0x22, 0x33});
  std::string line = "(0000000001.000000) vcan0 12345678##3";
  for (int i = 0; i < 64; ++i) line += "A5";
  r = parse_ok(line);
  CHECK_TRUE(r.frame.fd);
  CHECK_TRUE(r.frame.extended);
  UNSIGNED_LONGS_EQUAL(3u, r.frame.flags);
  UNSIGNED_LONGS_EQUAL(64u, r.frame.len);
  UNSIGNED_LONGS_EQUAL(0xA5u, r.frame.data[63]);
  r = parse_ok("(0000000001.000000) vcan0 123##0");
  CHECK_TRUE(r.frame.fd);
  UNSIGNED_LONGS_EQUAL(0u, r.frame.len);
}

TEST(candump_parse, error_frame) {
  const LogRecord r = parse_ok("(0000000001.000000) vcan0 20000004#0004000000000000");
  CHECK_TRUE(r.error_frame);
  CHECK_FALSE(r.frame.extended);
  UNSIGNED_LONGS_EQUAL(0x4u, r.frame.id);  // CAN_ERR_CRTL
  UNSIGNED_LONGS_EQUAL(8u, r.frame.len);
  UNSIGNED_LONGS_EQUAL(0x04u, r.frame.data[1]);
}

TEST(candump_parse, white_space_padding_and_line_ends) {
  // candump right-aligns shorter interface names when it listens on several.
  LogRecord r = parse_ok("(1700000000.500000)  can0 100#00\r\n");
  STRCMP_EQUAL("can0", r.iface.c_str());
  r = parse_ok("  (1700000000.500000)\tvcan10\t100#00   ");
  STRCMP_EQUAL("vcan10", r.iface.c_str());
  CHECK(r.time_us == 1700000000500000ull);
}

TEST(candump_parse, blank_and_comment_lines_are_not_records) {
  for (const char* line : {"", "   ", "\r", "# comment", "  # indented (1.000000) vcan0 123#"}) {
    LogRecord r;
    bool is_record = true;
    std::string reason;
    CHECK_TRUE(parse_line(line, r, is_record, reason));
    CHECK_FALSE(is_record);
  }
}

TEST(candump_parse, bad_lines_are_rejected_with_a_reason) {
  struct Bad {
    const char* line;
    const char* reason;
  };
  const Bad bad[] = {
      {"vcan0 123#1122", "missing timestamp \"(seconds.microseconds)\""},
      {"123#1122", "missing timestamp \"(seconds.microseconds)\""},
      {"(1700000000.123456) vcan0 123#11G2", "bad hex digit 'G' in the data"},
      {"(1700000000.123456) vcan0 12G#1122", "bad hex digit 'G' in the identifier"},
      {"(1700000000.123456) vcan0 123#112", "odd number of hex digits in the data"},
      {"(1700000000.123456) vcan0 123#11.2", "odd number of hex digits in the data"},
      {"(1700000000.123456) vcan0 123#112233445566778899", "more than 8 data bytes"},
      {"(1700000000.123456) vcan0 123#11.", "dangling '.' at the end of the data"},
      {"(1700000000.123456) vcan0 123#11..22", "two '.' separators in a row in the data"},
      {"(1700000000.123456) vcan0 800#11", "11-bit identifier greater than 0x7FF"},
      {"(1700000000.123456) vcan0 40000000#11", "29-bit identifier greater than 0x1FFFFFFF"},
      {"(1700000000.123456) vcan0 1234#11",
       "identifier must have 3 hex digits (11-bit) or 8 (29-bit), not 4"},
      {"(1700000000.123456) vcan0 1122", "missing '#' after the identifier"},
      {"(1700000000.123456) 123#1122", "missing interface name before the frame"},
      {"(1700000000.123456) vcan0", "truncated line: missing frame after the interface"},
      {"(1700000000.123456)", "truncated line: missing interface and frame"},
      {"(1700000000.12", "bad timestamp: need exactly 6 fractional digits (microseconds)"},
      {"(1700000000.123456", "bad timestamp: expected ')'"},
      {"(1700000000", "bad timestamp: expected '.' after the seconds"},
      {"(1700000000.1234) vcan0 123#", "bad timestamp: need exactly 6 fractional digits (microseconds)"},
      {"(1700000000.1234567) vcan0 123#", "bad timestamp: need exactly 6 fractional digits (microseconds)"},
      {"(.123456) vcan0 123#", "bad timestamp: no seconds"},
      {"(12345678901234.000000) vcan0 123#", "timestamp out of range"},
      {"(1700000000.123456)vcan0 123#", "expected white space after the timestamp"},
      {"(1700000000.123456) vcan0 123#1122 junk", "trailing junk after the frame"},
      {"(1700000000.123456) vcan0 123#R 5", "trailing junk after the frame"},
      {"(1700000000.123456) vcan0 123#R9", "bad remote frame length (one digit 0..8 expected)"},
      {"(1700000000.123456) vcan0 123#R12", "bad remote frame length (one digit 0..8 expected)"},
      {"(1700000000.123456) vcan0 123##", "missing CAN FD flags digit after \"##\""},
      {"(1700000000.123456) vcan0 123##X11", "bad CAN FD flags digit 'X'"},
      {"(1700000000.123456) vcan0 20000004#R", "an error frame cannot be a remote frame"},
      {"(1700000000.123456) vcan0 20000004##0", "an error frame cannot be a CAN FD frame"},
      {"(1700000000.123456) averyveryverylongname 123#", "interface name longer than 15 characters"},
      {"(1700000000.123456) vc(n0 123#", "bad character '(' in the interface name"},
  };
  for (const Bad& b : bad) {
    const std::string reason = parse_bad(b.line);
    STRCMP_EQUAL_TEXT(b.reason, reason.c_str(), b.line);
  }
  // More than 64 FD bytes.
  std::string line = "(0000000001.000000) vcan0 123##0";
  for (int i = 0; i < 65; ++i) line += "00";
  STRCMP_EQUAL("more than 64 data bytes", parse_bad(line).c_str());
}

TEST(candump_parse, largest_timestamp_is_exact) {
  // 13 digits of seconds: 9999999999999.999999 s = 9999999999999999999 us < 2^64.
  const LogRecord r = parse_ok("(9999999999999.999999) vcan0 123#");
  CHECK(r.time_us == 9999999999999999999ull);
}

TEST_GROUP(candump_format){};

// The exact text can-utils 2020.11 writes with `candump -L` (and -l): seconds
// padded to 10 digits, 6 fractional digits, "%03X" / "%08X" identifiers,
// upper-case data without separators, "R" / "R<len>", "##<flags>".
TEST(candump_format, matches_can_utils_literal_lines) {
  LogRecord r;
  r.time_us = 1000000;
  r.iface = "vcan0";
  r.frame.id = 0x123;
  r.frame.len = 4;
  const std::uint8_t deadbeef[4] = {0xDE, 0xAD, 0xBE, 0xEF};
  std::memcpy(r.frame.data, deadbeef, 4);
  STRCMP_EQUAL("(0000000001.000000) vcan0 123#DEADBEEF", format_line(r).c_str());

  r.time_us = 1700000000123456ull;
  r.frame.id = 0x1F334455;
  r.frame.extended = true;
  r.frame.len = 8;
  for (int i = 0; i < 8; ++i) r.frame.data[i] = static_cast<std::uint8_t>(0x11 * (i + 1));
  STRCMP_EQUAL("(1700000000.123456) vcan0 1F334455#1122334455667788", format_line(r).c_str());

  r.frame = CanFrame{};
  r.time_us = 42;
  r.frame.id = 0x7;
  STRCMP_EQUAL("(0000000000.000042) vcan0 007#", format_line(r).c_str());
  r.frame.remote = true;
  STRCMP_EQUAL("(0000000000.000042) vcan0 007#R", format_line(r).c_str());
  r.frame.len = 5;
  STRCMP_EQUAL("(0000000000.000042) vcan0 007#R5", format_line(r).c_str());
  r.frame.extended = true;
  STRCMP_EQUAL("(0000000000.000042) vcan0 00000007#R5", format_line(r).c_str());

  r.frame = CanFrame{};
  r.frame.id = 0x123;
  r.frame.fd = true;
  r.frame.flags = 0x1;
  r.frame.len = 3;
  r.frame.data[0] = 0x11;
  r.frame.data[1] = 0x22;
  r.frame.data[2] = 0x33;
  STRCMP_EQUAL("(0000000000.000042) vcan0 123##1112233", format_line(r).c_str());

  r.frame = CanFrame{};
  r.error_frame = true;
  r.frame.id = 0x4;
  r.frame.len = 8;
  r.frame.data[1] = 0x04;
  STRCMP_EQUAL("(0000000000.000042) vcan0 20000004#0004000000000000", format_line(r).c_str());
}

TEST(candump_format, clamps_len_and_masks_ids_like_can_utils) {
  CanFrame f;
  f.id = 0xFFF;  // 11-bit: masked to 0x7FF
  f.len = 12;    // classic: at most 8 bytes printed
  STRCMP_EQUAL("7FF#0000000000000000", format_frame(f).c_str());
  f.remote = true;
  f.len = 9;  // not a classic DLC: plain "R"
  STRCMP_EQUAL("7FF#R", format_frame(f).c_str());
}

TEST_GROUP(candump_round_trip){};

TEST(candump_round_trip, canonical_lines_format_back_identically) {
  const char* lines[] = {
      "(0000000001.000000) vcan0 123#DEADBEEF",
      "(1700000000.123456) vcan0 123#",
      "(1700000000.123456) vcan0 123#R",
      "(1700000000.123456) vcan0 123#R5",
      "(1700000000.123456) can1 1F334455#1122334455667788",
      "(1700000000.123456) vcan0 1F334455#R8",
      "(1700000000.123456) vcan0 123##1112233",
      "(1700000000.123456) vcan0 12345678##F",
      "(1700000000.123456) vcan0 20000100#0000000000000000",
      "(0000000000.000000) vcan0 000#00",
  };
  for (const char* line : lines) {
    STRCMP_EQUAL(line, format_line(parse_ok(line)).c_str());
  }
  // Non-canonical input formats in the canonical form.
  STRCMP_EQUAL("(0000000001.000000) vcan0 123#112233",
               format_line(parse_ok("(1.000000)   vcan0 123#11.22.33")).c_str());
}

TEST(candump_round_trip, random_records_survive_format_then_parse) {
  std::mt19937 rng(12345);  // fixed seed
  for (int n = 0; n < 5000; ++n) {
    LogRecord r;
    r.time_us = (static_cast<std::uint64_t>(rng()) << 20) ^ rng();
    r.iface = (n % 3 == 0) ? "vcan0" : (n % 3 == 1 ? "can12" : "slcan0");
    const std::uint32_t kind = rng() % 5;
    r.frame.extended = (rng() & 1u) != 0u;
    r.frame.id = r.frame.extended ? (rng() & 0x1FFFFFFFu) : (rng() & 0x7FFu);
    if (kind == 0) {
      r.frame.remote = true;
      r.frame.len = static_cast<std::uint8_t>(rng() % 9);
    } else if (kind == 1) {
      r.frame.fd = true;
      r.frame.flags = static_cast<std::uint8_t>(rng() & 0xFu);
      r.frame.len = static_cast<std::uint8_t>(rng() % 65);
    } else if (kind == 2) {
      r.error_frame = true;
      r.frame.extended = false;
      r.frame.id = rng() & 0x1FFFFFFFu;
      r.frame.len = 8;
    } else {
      r.frame.len = static_cast<std::uint8_t>(rng() % 9);
    }
    if (!r.frame.remote) {
      for (int i = 0; i < r.frame.len; ++i) r.frame.data[i] = static_cast<std::uint8_t>(rng());
    }
    const std::string line = format_line(r);
    const LogRecord p = parse_ok(line);
    CHECK(p.time_us == r.time_us);
    STRCMP_EQUAL(r.iface.c_str(), p.iface.c_str());
    UNSIGNED_LONGS_EQUAL(r.frame.id, p.frame.id);
    UNSIGNED_LONGS_EQUAL(r.frame.len, p.frame.len);
    CHECK_EQUAL(r.frame.extended, p.frame.extended);
    CHECK_EQUAL(r.frame.remote, p.frame.remote);
    CHECK_EQUAL(r.frame.fd, p.frame.fd);
    UNSIGNED_LONGS_EQUAL(r.frame.flags, p.frame.flags);
    CHECK_EQUAL(r.error_frame, p.error_frame);
    CHECK(std::memcmp(r.frame.data, p.frame.data, sizeof r.frame.data) == 0);
    STRCMP_EQUAL(line.c_str(), format_line(p).c_str());
  }
}

TEST_GROUP(candump_files){};

TEST(candump_files, read_log_reports_file_and_exact_line) {
  const std::string path = tmp_path("bad_line.log");
  write_text(path,
             "# a comment\n"                                  // 1
             "(1700000000.000000) vcan0 100#00\n"             // 2
             "\n"                                             // 3
             "(1700000000.010000) vcan0 100#01\r\n"           // 4
             "(1700000000.020000) vcan0 100#0G\n"             // 5
             "(1700000000.030000) vcan0 100#03\n");           // 6
  std::vector<LogRecord> out;
  std::string error;
  CHECK_FALSE(read_log(path, out, error));
  STRCMP_EQUAL((path + ":5: bad hex digit 'G' in the data").c_str(), error.c_str());
  CHECK(out.empty());

  write_text(path, "(1700000000.000000) vcan0 100#00\n\n\n(1700000000.010000) 100#01");
  CHECK_FALSE(read_log(path, out, error));
  STRCMP_EQUAL((path + ":4: missing interface name before the frame").c_str(), error.c_str());
}

TEST(candump_files, read_log_skips_blank_and_comment_lines) {
  const std::string path = tmp_path("good.log");
  write_text(path,
             "# recorded by candump -L\n"
             "(1700000000.000000) vcan0 100#00\n"
             "\n"
             "(1700000000.010000) vcan0 101#R\n"
             "(1700000000.020000) vcan0 12345678#AABB");  // no final newline
  std::vector<LogRecord> out;
  out.resize(3);  // cleared by read_log
  std::string error;
  CHECK_TRUE(read_log(path, out, error));
  UNSIGNED_LONGS_EQUAL(3u, out.size());
  UNSIGNED_LONGS_EQUAL(0x100u, out[0].frame.id);
  CHECK_TRUE(out[1].frame.remote);
  CHECK(out[2].time_us == 1700000000020000ull);
  CHECK_TRUE(out[2].frame.extended);
}

TEST(candump_files, read_log_cannot_open) {
  const std::string path = tmp_path("does-not-exist.log");
  std::remove(path.c_str());
  std::vector<LogRecord> out;
  std::string error;
  CHECK_FALSE(read_log(path, out, error));
  STRCMP_EQUAL((path + ": cannot open: No such file or directory").c_str(), error.c_str());
}

TEST(candump_files, write_then_read_gives_the_same_records) {
  std::vector<LogRecord> recs;
  for (int i = 0; i < 20; ++i) {
    LogRecord r;
    r.time_us = 1700000000000000ull + static_cast<std::uint64_t>(i) * 10000u;
    r.iface = "vcan0";
    r.frame.id = 0x100u + static_cast<std::uint32_t>(i);
    r.frame.len = 8;
    for (int b = 0; b < 8; ++b) r.frame.data[b] = static_cast<std::uint8_t>(i * 8 + b);
    recs.push_back(r);
  }
  const std::string path = tmp_path("written.log");
  std::string error;
  CHECK_TRUE(write_log(path, recs, error));
  std::ifstream in(path);
  std::string first;
  std::getline(in, first);
  STRCMP_EQUAL("(1700000000.000000) vcan0 100#0001020304050607", first.c_str());
  std::vector<LogRecord> back;
  CHECK_TRUE(read_log(path, back, error));
  UNSIGNED_LONGS_EQUAL(recs.size(), back.size());
  for (std::size_t i = 0; i < recs.size(); ++i) {
    STRCMP_EQUAL(format_line(recs[i]).c_str(), format_line(back[i]).c_str());
  }
}

TEST(candump_files, write_log_reports_an_unwritable_path) {
  const std::string path = tmp_path("no-such-dir/x.log");
  std::string error;
  CHECK_FALSE(write_log(path, {}, error));
  STRCMP_EQUAL((path + ": cannot open for writing: No such file or directory").c_str(),
               error.c_str());
}

// can-utils' own parser (log2asc uses lib.c's parse_canframe) reads what
// write_log writes, frame for frame: identifier, kind, length and bytes.
TEST(candump_files, can_utils_log2asc_reads_what_write_log_writes) {
  if (std::system("command -v log2asc >/dev/null 2>&1") != 0) {
    FAIL("log2asc (Debian package can-utils, tools/debian-packages.txt) is not installed");
  }
  std::vector<LogRecord> recs;
  std::mt19937 rng(7);
  for (int i = 0; i < 200; ++i) {
    LogRecord r;
    r.time_us = 1700000000000000ull + static_cast<std::uint64_t>(i) * 1000u;
    r.iface = "vcan0";
    r.frame.extended = (i % 4) == 1;
    r.frame.id = r.frame.extended ? (rng() & 0x1FFFFFFFu) : (rng() & 0x7FFu);
    r.frame.remote = (i % 5) == 2;
    r.frame.len = static_cast<std::uint8_t>(rng() % 9);
    if (!r.frame.remote) {
      for (int b = 0; b < r.frame.len; ++b) r.frame.data[b] = static_cast<std::uint8_t>(rng());
    }
    recs.push_back(r);
  }
  const std::string log = tmp_path("for_log2asc.log");
  const std::string asc = tmp_path("for_log2asc.asc");
  std::string error;
  CHECK_TRUE(write_log(log, recs, error));
  const std::string cmd = "log2asc -I '" + log + "' -O '" + asc + "' vcan0";
  LONGS_EQUAL(0, std::system(cmd.c_str()));

  // ASC lines: "<time> 1  <id>[x]  Rx   d <dlc> <bytes...>" or "... r <dlc>".
  std::ifstream in(asc);
  std::string line;
  std::size_t k = 0;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    double t = 0.0;
    std::string chan, id, dir, kind;
    if (!(ss >> t >> chan >> id >> dir >> kind) || dir != "Rx") continue;
    if (k >= recs.size()) FAIL("log2asc printed more frames than written");
    const LogRecord& r = recs[k++];
    const bool ext = !id.empty() && id.back() == 'x';
    if (ext) id.pop_back();
    CHECK_EQUAL(r.frame.extended, ext);
    UNSIGNED_LONGS_EQUAL(r.frame.id, std::stoul(id, nullptr, 16));
    STRCMP_EQUAL(r.frame.remote ? "r" : "d", kind.c_str());
    unsigned dlc = 99;
    ss >> dlc;
    UNSIGNED_LONGS_EQUAL(r.frame.len, dlc);
    if (!r.frame.remote) {
      for (unsigned b = 0; b < dlc; ++b) {
        std::string byte;
        ss >> byte;
        UNSIGNED_LONGS_EQUAL(r.frame.data[b], std::stoul(byte, nullptr, 16));
      }
    }
    // Relative time from the first frame, in ms, as log2asc prints it.
    DOUBLES_EQUAL(static_cast<double>(k - 1) * 0.001, t, 1e-7);
  }
  UNSIGNED_LONGS_EQUAL(recs.size(), k);
}

TEST_GROUP(candump_robustness){};

// Random corruptions of good lines (fixed seed): every line is either rejected
// with a reason or accepted as a record whose canonical form parses back to
// the same record; nothing reads out of bounds (run under the sanitizers).
TEST(candump_robustness, corrupted_lines_are_rejected_or_consistent) {
  const char* seeds[] = {
      "(1700000000.123456) vcan0 123#1122334455667788",
      "(0000000001.000000) vcan0 1F334455#11.22.33",
      "(0000000001.000000) can1 123#R5",
      "(0000000001.000000) vcan0 123##1112233",
      "(0000000001.000000) vcan0 20000004#0004000000000000",
  };
  const char alphabet[] = "0123456789ABCDEFabcdefRr#.() \t\r\nxG-";
  std::mt19937 rng(31337);
  std::size_t accepted = 0, rejected = 0;
  for (int n = 0; n < 20000; ++n) {
    std::string line = seeds[rng() % 5];
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits; ++e) {
      const std::size_t pos = line.empty() ? 0 : rng() % line.size();
      const char c = alphabet[rng() % (sizeof alphabet - 1)];
      switch (rng() % 4) {
        case 0: if (!line.empty()) line[pos] = c; break;
        case 1: line.insert(line.begin() + static_cast<long>(pos), c); break;
        case 2: if (!line.empty()) line.erase(pos, 1); break;
        default: line.resize(pos); break;  // truncation
      }
    }
    LogRecord r;
    bool is_record = false;
    std::string reason;
    if (!parse_line(line, r, is_record, reason)) {
      CHECK_TEXT(!reason.empty(), line.c_str());
      ++rejected;
      continue;
    }
    if (!is_record) continue;
    ++accepted;
    const std::string canon = format_line(r);
    const LogRecord p = parse_ok(canon);
    STRCMP_EQUAL_TEXT(canon.c_str(), format_line(p).c_str(), line.c_str());
    CHECK(p.time_us == r.time_us);
  }
  CHECK(accepted > 1000);  // the corruptions are not all fatal ...
  CHECK(rejected > 1000);  // ... nor all harmless
}

TEST_GROUP(candump_fast_path){};

namespace {

namespace candump = betamu::candump;

/// The fast path's result on line equals the general parser's: when
/// parse_line_fast accepts a line, parse_line_general gives a record with
/// the same fields (the whole frame, bytes beyond the length included).
/// Returns whether the fast path took it.
bool fast_agrees(const std::string& line) {
  candump::Line fast;
  candump::Line general;
  const auto n = static_cast<std::uint32_t>(line.size());
  const bool took = candump::detail::parse_line_fast(line.data(), n, fast);
  const candump::Status st = candump::parse_line_general(line.data(), n, general);
  candump::Line via;
  const candump::Status st_via = candump::parse_line(line.data(), n, via);
  CHECK_TEXT(st_via == st, line.c_str());  // parse_line: the general parser's status
  if (!took) return false;
  CHECK_TEXT(st == candump::Status::Record, line.c_str());
  CHECK_TEXT(fast.time_us == general.time_us, line.c_str());
  CHECK_TEXT(fast.iface == general.iface && fast.iface_len == general.iface_len, line.c_str());
  CHECK_TEXT(fast.direction == general.direction, line.c_str());
  CHECK_TEXT(fast.error_frame == general.error_frame, line.c_str());
  const CanFrame& a = fast.frame;
  const CanFrame& b = general.frame;
  CHECK_TEXT(a.id == b.id && a.len == b.len && a.extended == b.extended && a.remote == b.remote &&
                 a.fd == b.fd && a.flags == b.flags && std::memcmp(a.data, b.data, sizeof a.data) == 0,
             line.c_str());
  return true;
}

}  // namespace

// The lines betamu and candump -L write take the fast path.
TEST(candump_fast_path, takes_the_canonical_lines) {
  CHECK(fast_agrees("(1700000000.000533) vcan0 120#710167010000308E"));
  CHECK(fast_agrees("(1700000000.000533) vcan0 120#710167010000308E\r"));
  CHECK(fast_agrees("(0000000001.999999) can1 7FF#"));
  CHECK(fast_agrees("(9999999999.000000) vcan0 1FFFFFFF#aaBBccDD"));
  CHECK(fast_agrees("(1700000000.123456) abcdefghijklmno 000#00112233445566"));
  CHECK(fast_agrees("(1700000000.123456) v 001#ff  "));
}

// Every line the general parser handles differently (other digit counts,
// separators, remote, FD and error frames, directions, errors) leaves the
// fast path, and around the canonical lines every single edit either keeps
// the general parser's result or leaves the fast path: all
// substitutions, insertions and deletions of one character, exhaustively.
TEST(candump_fast_path, agrees_with_the_general_parser_on_every_single_edit) {
  const char* other[] = {
      "(1.000000) vcan0 123#11", "(17000000000.000000) vcan0 123#11",
      "(1700000000.12345) vcan0 123#11", "(1700000000.1234567) vcan0 123#11",
      "(1700000000.123456)  vcan0 123#11", "(1700000000.123456)\tvcan0 123#11",
      "(1700000000.123456) vcan0  123#11", " (1700000000.123456) vcan0 123#11",
      "(1700000000.123456) vcan0 123#11.22", "(1700000000.123456) vcan0 123#R",
      "(1700000000.123456) vcan0 123##1AABB", "(1700000000.123456) vcan0 20000004#0004000000000000",
      "(1700000000.123456) vcan0 123#11 R", "(1700000000.123456) vcan0 800#11",
      "(1700000000.123456) vcan0 3FFFFFFF#11", "(1700000000.123456) abcdefghijklmnop 123#11",
      "(1700000000.123456) vcan0 123#112233445566778899", "(1700000000.123456) vcan0 123#1",
      "(1700000000.123456) vc#n0 123#11", "(1700000000.123456) vcan0 12#11",
  };
  for (const char* line : other) CHECK_FALSE_TEXT(fast_agrees(line), line);

  const char* seeds[] = {
      "(1700000000.000533) vcan0 120#710167010000308E",
      "(1700000000.123456) can1 1ABCDEF0#0011",
      "(0000000000.000000) v 7FF#",
  };
  // Characters at the grammar's boundaries: digits, hex letters of both
  // cases, the next letters, the separators, white space, NUL and bytes >= 0x80.
  const char alphabet[] = "0189:/AFGafg@`#.()RrT \t\r\n\x7f\x80\xff";
  std::size_t fast = 0;
  std::size_t edits = 0;
  for (const char* seed : seeds) {
    const std::string base = seed;
    for (std::size_t pos = 0; pos <= base.size(); ++pos) {
      std::vector<std::string> lines;
      for (std::size_t c = 0; c < sizeof alphabet - 1; ++c) {
        const char ch = alphabet[c];
        if (pos < base.size()) {
          std::string s = base;
          s[pos] = ch;
          lines.push_back(s);
        }
        std::string ins = base;
        ins.insert(ins.begin() + static_cast<long>(pos), ch);
        lines.push_back(ins);
      }
      lines.push_back(std::string(1, '\0') + base);
      if (pos < base.size()) lines.push_back(std::string(base).erase(pos, 1));
      lines.push_back(base.substr(0, pos));  // truncations
      for (const std::string& s : lines) {
        ++edits;
        if (fast_agrees(s)) ++fast;
      }
    }
  }
  // Both sides are exercised: many edits keep a canonical line (a digit for
  // a digit, a hex digit for a hex digit), most leave it.
  CHECK(fast > 300);
  CHECK(edits - fast > 2000);
}
