// The on-target replay's candump line parser and formatter
// (firmware/ecu/mps2/candump_line.*) against the host's (tools/canlog): the
// target must read the logs the host writes and write the lines the host
// replay writes, byte for byte.
#include <cstdint>
#include <cstring>
#include <string>

#include "betamu/canlog/candump_log.hpp"
#include "candump_line.hpp"

#include <CppUTest/TestHarness.h>

namespace hal = betamu::hal;
using betamu::ecu::LogLine;

namespace {

std::uint32_t lcg(std::uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return s >> 8;
}

bool same_frame(const hal::CanFrame& a, const hal::CanFrame& b) {
  if (a.id != b.id || a.len != b.len || a.extended != b.extended || a.remote != b.remote ||
      a.fd != b.fd) {
    return false;
  }
  if (a.remote) return true;
  return std::memcmp(a.data, b.data, a.len) == 0;
}

}  // namespace

TEST_GROUP(CandumpLine){};

TEST(CandumpLine, formats_like_the_host_and_reads_back_2000_random_frames) {
  std::uint32_t seed = 12345;
  for (int i = 0; i < 2000; ++i) {
    betamu::canlog::LogRecord r;
    r.time_us = 1700000000000000ull + lcg(seed) * 997ull;
    r.iface = (i % 2) ? "vcan0" : "can1";
    r.frame.extended = (lcg(seed) % 4u) == 0u;
    r.frame.id = r.frame.extended ? lcg(seed) & 0x1FFFFFFFu : lcg(seed) & 0x7FFu;
    r.frame.remote = (lcg(seed) % 10u) == 0u;
    r.frame.len = static_cast<std::uint8_t>(lcg(seed) % 9u);
    for (int b = 0; b < 8; ++b) r.frame.data[b] = static_cast<std::uint8_t>(lcg(seed));
    if (r.frame.remote) std::memset(r.frame.data, 0, sizeof r.frame.data);
    const std::string host = betamu::canlog::format_line(r) + "\n";
    char target[128];
    const std::uint32_t n = betamu::ecu::format_candump_line(r.time_us, r.iface.c_str(), r.frame,
                                                             target, sizeof target);
    STRCMP_EQUAL(host.c_str(), target);
    UNSIGNED_LONGS_EQUAL(host.size(), n);
    LogLine l;
    CHECK(betamu::ecu::parse_candump_line(target, n - 1u, l));  // without the newline
    UNSIGNED_LONGLONGS_EQUAL(r.time_us, l.time_us);
    STRCMP_EQUAL(r.iface.c_str(), l.iface);
    CHECK(same_frame(r.frame, l.frame));
    CHECK_FALSE(l.error_frame);
  }
}

TEST(CandumpLine, agrees_with_the_host_parser_on_other_forms) {
  const char* lines[] = {
      "(1700000000.000533) vcan0 120#5A02500200003080",
      "(0000000001.000000) can0 7FF#",
      "(1.000001) can0 123#R",
      "(1.000001) can0 123#R5",
      "(1.000002) can0 12345678#11.22.33",
      "(1.000003) can0 20000004#0004000000000000",  // error frame
      "(1.000004) can0 123##1112233445566778899",   // CAN FD, BRS
  };
  for (const char* s : lines) {
    betamu::canlog::LogRecord r;
    bool is_record = false;
    std::string reason;
    CHECK_TEXT(betamu::canlog::parse_line(s, r, is_record, reason) && is_record, s);
    LogLine l;
    CHECK_TEXT(betamu::ecu::parse_candump_line(s, static_cast<std::uint32_t>(std::strlen(s)), l), s);
    UNSIGNED_LONGLONGS_EQUAL(r.time_us, l.time_us);
    CHECK_EQUAL(r.error_frame, l.error_frame);
    if (!r.error_frame) CHECK_TEXT(same_frame(r.frame, l.frame), s);
  }
}

TEST(CandumpLine, rejects_malformed_lines) {
  const char* bad[] = {
      "",
      "1700000000.000533 vcan0 120#00",     // no parentheses
      "(1700000000.00053) vcan0 120#00",    // 5 digits of microseconds
      "(1700000000.000533) vcan0 12#00",    // 2-digit id
      "(1700000000.000533) vcan0 120:00",   // no '#'
      "(1700000000.000533) vcan0 120#0",    // half a byte
      "(1700000000.000533) vcan0 120#001122334455667788",  // 9 bytes
      "(1700000000.000533) vcan0 120#00 x", // trailing garbage
  };
  for (const char* s : bad) {
    LogLine l;
    CHECK_FALSE_TEXT(betamu::ecu::parse_candump_line(s, static_cast<std::uint32_t>(std::strlen(s)), l), s);
  }
}

TEST(CandumpLine, too_small_an_output_buffer_writes_nothing) {
  hal::CanFrame f;
  f.id = 0x200;
  f.len = 8;
  char out[20] = {};
  UNSIGNED_LONGS_EQUAL(0, betamu::ecu::format_candump_line(1u, "vcan0", f, out, sizeof out));
  STRCMP_EQUAL("", out);
}
