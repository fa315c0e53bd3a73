#include "candump_line.hpp"

#include "betamu/candump/candump_line.hpp"

namespace betamu::ecu {

bool parse_candump_line(const char* s, std::uint32_t n, LogLine& out) {
  candump::Line l;
  if (candump::parse_line(s, n, l) != candump::Status::Record) return false;
  out.time_us = l.time_us;
  // iface_len is 1..15 by the grammar: it fits with its NUL.
  std::uint32_t k = 0;
  for (; k < l.iface_len && k + 1u < sizeof(out.iface); ++k) out.iface[k] = l.iface[k];
  out.iface[k] = '\0';
  out.frame = l.frame;
  out.error_frame = l.error_frame;
  return true;
}

std::uint32_t format_candump_line(std::uint64_t time_us, const char* iface, const hal::CanFrame& f,
                                  char* out, std::uint32_t cap) {
  std::uint32_t iface_len = 0;
  while (iface_len < 15u && iface[iface_len] != '\0') ++iface_len;
  char tmp[candump::kMaxFormattedLine + 2u];
  const std::uint32_t n =
      candump::format_line(time_us, iface, iface_len, f, false, tmp, candump::kMaxFormattedLine);
  // The line, its newline and a NUL must fit.
  if (n > candump::kMaxFormattedLine || n + 2u > cap) return 0u;
  for (std::uint32_t k = 0; k < n; ++k) out[k] = tmp[k];
  out[n] = '\n';
  out[n + 1u] = '\0';
  return n + 1u;
}

}  // namespace betamu::ecu
