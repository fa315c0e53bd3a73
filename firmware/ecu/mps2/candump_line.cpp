#include "candump_line.hpp"

namespace betamu::ecu {

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

constexpr char kHex[] = "0123456789ABCDEF";

}  // namespace

bool parse_candump_line(const char* s, std::uint32_t n, LogLine& out) {
  std::uint32_t i = 0;
  while (i < n && (s[i] == ' ' || s[i] == '\t')) ++i;
  if (i >= n || s[i] != '(') return false;
  ++i;
  std::uint64_t sec = 0;
  std::uint32_t digits = 0;
  while (i < n && s[i] >= '0' && s[i] <= '9' && digits < 12u) {
    sec = sec * 10u + static_cast<std::uint64_t>(s[i] - '0');
    ++i;
    ++digits;
  }
  if (digits == 0u || i >= n || s[i] != '.') return false;
  ++i;
  std::uint64_t usec = 0;
  digits = 0;
  while (i < n && s[i] >= '0' && s[i] <= '9' && digits < 6u) {
    usec = usec * 10u + static_cast<std::uint64_t>(s[i] - '0');
    ++i;
    ++digits;
  }
  if (digits != 6u || i >= n || s[i] != ')') return false;
  ++i;
  out.time_us = sec * 1000000u + usec;
  if (i >= n || s[i] != ' ') return false;
  ++i;
  std::uint32_t k = 0;
  while (i < n && s[i] != ' ' && k + 1u < sizeof(out.iface)) out.iface[k++] = s[i++];
  out.iface[k] = '\0';
  if (k == 0u || i >= n || s[i] != ' ') return false;
  ++i;
  std::uint32_t id = 0;
  std::uint32_t id_digits = 0;
  int v = 0;
  while (i < n && (v = hex_value(s[i])) >= 0 && id_digits < 8u) {
    id = (id << 4) | static_cast<std::uint32_t>(v);
    ++i;
    ++id_digits;
  }
  if ((id_digits != 3u && id_digits != 8u) || i >= n || s[i] != '#') return false;
  ++i;
  out.frame = hal::CanFrame{};
  out.error_frame = id_digits == 8u && (id & 0x20000000u) != 0u;
  out.frame.extended = id_digits == 8u;
  out.frame.id = id & (id_digits == 8u ? 0x1FFFFFFFu : 0x7FFu);
  if (i < n && s[i] == 'R') {  // remote frame, optional length digit
    out.frame.remote = true;
    ++i;
    if (i < n && s[i] >= '0' && s[i] <= '8') out.frame.len = static_cast<std::uint8_t>(s[i] - '0');
    return true;
  }
  std::uint32_t max_len = 8;
  if (i < n && s[i] == '#') {  // CAN FD: ##F then up to 64 bytes
    out.frame.fd = true;
    ++i;
    if (i >= n || hex_value(s[i]) < 0) return false;
    out.frame.flags = static_cast<std::uint8_t>(hex_value(s[i]));
    ++i;
    max_len = 64;
  }
  std::uint32_t len = 0;
  while (i < n) {
    if (s[i] == '.') {  // candump's optional byte separator
      ++i;
      continue;
    }
    const int hi = hex_value(s[i]);
    const int lo = i + 1u < n ? hex_value(s[i + 1u]) : -1;
    if (hi < 0 || lo < 0 || len >= max_len) break;
    out.frame.data[len++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2u;
  }
  while (i < n && (s[i] == ' ' || s[i] == '\t')) ++i;
  if (i != n) return false;
  out.frame.len = static_cast<std::uint8_t>(len);
  return true;
}

std::uint32_t format_candump_line(std::uint64_t time_us, const char* iface, const hal::CanFrame& f,
                                  char* out, std::uint32_t cap) {
  char tmp[200];
  std::uint32_t n = 0;
  const auto put = [&](char c) {
    if (n + 1u < sizeof(tmp)) tmp[n++] = c;
  };
  const auto put_dec = [&](std::uint64_t v, int min_digits) {
    char d[24];
    int k = 0;
    do {
      d[k++] = static_cast<char>('0' + static_cast<int>(v % 10u));
      v /= 10u;
    } while (v != 0u && k < 20);
    while (k < min_digits) d[k++] = '0';
    while (k > 0) put(d[--k]);
  };
  const auto put_hex = [&](std::uint32_t v, int digits) {
    for (int k = digits - 1; k >= 0; --k) put(kHex[(v >> (4 * k)) & 0xFu]);
  };
  put('(');
  put_dec(time_us / 1000000u, 10);
  put('.');
  put_dec(time_us % 1000000u, 6);
  put(')');
  put(' ');
  for (std::uint32_t k = 0; iface[k] != '\0' && k < 15u; ++k) put(iface[k]);
  put(' ');
  if (f.extended) {
    put_hex(f.id & 0x1FFFFFFFu, 8);
  } else {
    put_hex(f.id & 0x7FFu, 3);
  }
  put('#');
  if (f.remote) {
    put('R');
    if (f.len != 0u && f.len <= 8u) put(static_cast<char>('0' + f.len));
  } else {
    const std::uint32_t len = f.len > 8u ? 8u : f.len;
    for (std::uint32_t k = 0; k < len; ++k) put_hex(f.data[k], 2);
  }
  put('\n');
  if (n + 1u > cap) return 0u;
  for (std::uint32_t k = 0; k < n; ++k) out[k] = tmp[k];
  out[n] = '\0';
  return n;
}

}  // namespace betamu::ecu
