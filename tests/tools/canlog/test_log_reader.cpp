// The log reader for foreign formats (betamu/canlog/log_reader.hpp): the
// direction field, Vector ASC, gzip, BLF refusal and several interfaces.
// Expected values are the frames written by hand into each file.
#include <zlib.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "betamu/canlog/log_reader.hpp"

#include <CppUTest/TestHarness.h>

using betamu::canlog::LogFormat;
using betamu::canlog::LogReadInfo;
using betamu::canlog::LogReadOptions;
using betamu::canlog::LogRecord;
using betamu::canlog::read_any_log;

namespace {

std::string temp_path(const char* name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr ? dir : "/tmp") + "/betamu_test_log_reader_" + name;
}

std::string write_file(const char* name, const std::string& content) {
  const std::string p = temp_path(name);
  std::ofstream o(p, std::ios::binary | std::ios::trunc);
  o << content;
  return p;
}

std::string gzip(const std::string& text) {
  z_stream z{};
  deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
  std::string out(text.size() + 1024, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  z.avail_in = static_cast<uInt>(text.size());
  z.next_out = reinterpret_cast<Bytef*>(&out[0]);
  z.avail_out = static_cast<uInt>(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

const char* const kCandump =
    "(1700000000.100000) vcan0 100#1122334455667788\n"
    "(1700000000.110000) vcan0 101#0102\n"
    "(1700000000.120000) vcan0 12345678#R\n";

void check_three(const std::vector<LogRecord>& r) {
  LONGS_EQUAL(3, r.size());
  LONGS_EQUAL(0x100, r[0].frame.id);
  LONGS_EQUAL(8, r[0].frame.len);
  LONGS_EQUAL(0x11, r[0].frame.data[0]);
  LONGS_EQUAL(0x88, r[0].frame.data[7]);
  LONGS_EQUAL(0x101, r[1].frame.id);
  LONGS_EQUAL(2, r[1].frame.len);
  LONGS_EQUAL(0x02, r[1].frame.data[1]);
  LONGS_EQUAL(0x12345678, r[2].frame.id);
  CHECK_TRUE(r[2].frame.extended);
  CHECK_TRUE(r[2].frame.remote);
  // 10 ms apart whatever the clock's origin.
  CHECK(r[1].time_us - r[0].time_us == 10000u);
  CHECK(r[2].time_us - r[1].time_us == 10000u);
}

}  // namespace

TEST_GROUP(log_reader){};

TEST(log_reader, candump_direction_field_as_python_can_and_asc2log_write_it) {
  const std::string p = write_file("dir.log",
                                   "(1700000000.100000) vcan0 100#1122334455667788 R\n"
                                   "(1700000000.110000) vcan0 101#0102 T\n"
                                   "(1700000000.120000) vcan0 12345678#R R\n");
  std::vector<LogRecord> r;
  LogReadInfo info;
  std::string error;
  CHECK_TRUE_TEXT(read_any_log(p, LogReadOptions{}, r, info, error), error.c_str());
  check_three(r);
  LONGS_EQUAL('R', r[0].direction);
  LONGS_EQUAL('T', r[1].direction);
  CHECK_TRUE(info.format == LogFormat::Candump);
  // Anything else after the frame is still junk.
  const std::string bad = write_file("dir_bad.log", "(1700000000.100000) vcan0 100#11 X\n");
  CHECK_FALSE(read_any_log(bad, LogReadOptions{}, r, info, error));
  STRCMP_CONTAINS(":1: trailing junk after the frame", error.c_str());
}

TEST(log_reader, asc_as_log2asc_writes_it_hex_absolute) {
  const std::string p = write_file("abs.asc",
                                   "date Tue Nov 14 22:13:20 2023\n"
                                   "base hex  timestamps absolute\n"
                                   "no internal events logged\n"
                                   "   0.000000 1  100             Rx   d 8 11 22 33 44 55 66 77 88\n"
                                   "   0.010000 1  101             Tx   d 2 01 02\n"
                                   "   0.020000 1  12345678x       Rx   r 0\n");
  std::vector<LogRecord> r;
  LogReadInfo info;
  std::string error;
  CHECK_TRUE_TEXT(read_any_log(p, LogReadOptions{}, r, info, error), error.c_str());
  CHECK_TRUE(info.format == LogFormat::Asc);
  check_three(r);
  CHECK(r[0].time_us == 0u);
  STRCMP_EQUAL("ch1", r[0].iface.c_str());
  LONGS_EQUAL('T', r[1].direction);
}

TEST(log_reader, asc_decimal_base_relative_times_and_events_python_can_writes) {
  const std::string p = write_file(
      "rel.asc",
      "date Fri Dec 18 03:58:28.079 PM 2026\n"
      "base dec  timestamps relative\n"
      "internal events logged\n"
      "Begin Triggerblock Tue Nov 14 10:13:20.1 PM 2023\n"
      " 0.000000 Start of measurement\n"
      " 0.000000 1  256             Rx   d 8 17 34 51 68 85 102 119 136 Length = 0 BitCount = 0\n"
      " 0.005000 1  Statistic: D 0 R 0 XD 0 XR 0 E 0 O 0 B 0.00%\n"
      " 0.005000 1  257             Rx   d 2 1 2\n"
      " 0.010000 1  ErrorFrame\n"
      " 0.000000 CANFD   1 Rx        300                                   0 0 8  8 11 22 33 44 55 66 77 88\n"
      " 0.000000 1  305419896x      Rx   r\n"
      "End TriggerBlock\n");
  std::vector<LogRecord> r;
  LogReadInfo info;
  std::string error;
  CHECK_TRUE_TEXT(read_any_log(p, LogReadOptions{}, r, info, error), error.c_str());
  LONGS_EQUAL(5, r.size());
  LONGS_EQUAL(0x100, r[0].frame.id);
  LONGS_EQUAL(0x88, r[0].frame.data[7]);
  LONGS_EQUAL(0x101, r[1].frame.id);
  CHECK(r[1].time_us == 10000u);  // 0 + 0.005 (statistic) + 0.005
  CHECK_TRUE(r[2].error_frame);
  CHECK(r[2].time_us == 20000u);
  CHECK_TRUE(r[3].frame.fd);
  LONGS_EQUAL(300, r[3].frame.id);  // base dec
  LONGS_EQUAL(0x12345678, r[4].frame.id);
  CHECK_TRUE(r[4].frame.remote);
  LONGS_EQUAL(1, info.other_events);
}

TEST(log_reader, asc_malformed_frame_lines_name_their_line) {
  struct Bad {
    const char* line;
    const char* reason;
  };
  const Bad bad[] = {
      {"   0.000000 1  100 Rx d 8 11 22", ":3: fewer data bytes than the DLC"},
      {"   0.000000 1  1G0 Rx d 1 11", ":3: bad identifier \"1G0\""},
      {"   0.000000 1  800 Rx d 1 11", ":3: bad identifier \"800\""},
      {"   0.000000 1  100 Rx d 9 11", ":3: bad DLC \"9\" (0..8 expected)"},
      {"   0.000000 1  100 Rx q 1 11", ":3: expected 'd' or 'r' after the direction"},
      {"   0.000000 1  100 Rx d 1 1FF", ":3: bad data byte \"1FF\""},
  };
  for (const Bad& b : bad) {
    const std::string p =
        write_file("bad.asc", std::string("date x\nbase hex  timestamps absolute\n") + b.line + "\n");
    std::vector<LogRecord> r;
    LogReadInfo info;
    std::string error;
    CHECK_FALSE_TEXT(read_any_log(p, LogReadOptions{}, r, info, error), b.line);
    STRCMP_CONTAINS(b.reason, error.c_str());
    CHECK_TRUE(r.empty());
  }
}

TEST(log_reader, gzip_compressed_logs_of_either_format) {
  std::vector<LogRecord> r;
  LogReadInfo info;
  std::string error;
  const std::string p = write_file("z.log.gz", gzip(kCandump));
  CHECK_TRUE_TEXT(read_any_log(p, LogReadOptions{}, r, info, error), error.c_str());
  CHECK_TRUE(info.gzip);
  check_three(r);
  // Two gzip members (cat a.gz b.gz) are one log.
  const std::string two = write_file("z2.log.gz", gzip("(1700000000.100000) vcan0 100#1122334455667788\n") +
                                                      gzip("(1700000000.110000) vcan0 101#0102\n"
                                                           "(1700000000.120000) vcan0 12345678#R\n"));
  CHECK_TRUE_TEXT(read_any_log(two, LogReadOptions{}, r, info, error), error.c_str());
  check_three(r);
  // Truncated data is an error, not a short log.
  const std::string full = gzip(kCandump);
  const std::string cut = write_file("cut.log.gz", full.substr(0, full.size() / 2));
  CHECK_FALSE(read_any_log(cut, LogReadOptions{}, r, info, error));
  STRCMP_CONTAINS("bad or truncated gzip data", error.c_str());
}

TEST(log_reader, blf_is_refused_with_a_conversion_command) {
  const std::string p = write_file("x.blf", std::string("LOGG\x90\0\0\0", 8) + std::string(200, '\0'));
  std::vector<LogRecord> r;
  LogReadInfo info;
  std::string error;
  CHECK_FALSE(read_any_log(p, LogReadOptions{}, r, info, error));
  STRCMP_CONTAINS("BLF", error.c_str());
  STRCMP_CONTAINS("python3 -m can.logconvert", error.c_str());
}

TEST(log_reader, several_interfaces_are_refused_without_a_selection_and_selected_with_one) {
  const std::string p = write_file("two.log",
                                   "(1700000000.100000) vcan0 100#1122334455667788\n"
                                   "(1700000000.105000) vcan1 100#FFFFFFFFFFFFFFFF\n"
                                   "(1700000000.110000) vcan0 101#0102\n"
                                   "(1700000000.120000) vcan0 12345678#R\n");
  std::vector<LogRecord> r;
  LogReadInfo info;
  std::string error;
  CHECK_FALSE(read_any_log(p, LogReadOptions{}, r, info, error));
  STRCMP_CONTAINS("frames of 2 interfaces (vcan0, vcan1); select one with --interface NAME",
                  error.c_str());
  LogReadOptions sel;
  sel.interface = "vcan0";
  CHECK_TRUE_TEXT(read_any_log(p, sel, r, info, error), error.c_str());
  check_three(r);
  LONGS_EQUAL(1, info.other_interfaces);
  sel.interface = "can7";
  CHECK_FALSE(read_any_log(p, sel, r, info, error));
  STRCMP_CONTAINS("no frames on interface can7 (the log has vcan0, vcan1)", error.c_str());
}
