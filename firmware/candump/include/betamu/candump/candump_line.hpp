// candump log lines, the text format `candump -l` writes to a file and
// `candump -L` to stdout, one frame a line:
//
//   (1700000000.123456) vcan0 123#1122334455667788
//
// The one grammar of betamu: the host's log reader (tools/canlog) and the
// on-target replay (firmware/ecu/mps2) both parse and format lines with the
// functions below. Header-only; no heap, no exceptions, no standard library
// beyond <cstdint>; every loop is bounded by the line's length. Errors are
// codes (Status) with the offending character or count beside them, so that
// the host can word its messages and the target needs no strings.
//
// Grammar accepted (docs/can-protocol.md, "Log files"):
//   line      := ws* ( record | '#' any* )? ws*          (blank and comment lines)
//   record    := '(' SEC '.' USEC ')' ws+ IFACE ws+ FRAME ( ws+ DIR )?
//   ws        := ' ' | '\t' | '\r' | '\n'
//   DIR       := 'R' | 'T'   (direction, as python-can and asc2log write it)
//   SEC       := 1..13 decimal digits; USEC := exactly 6 decimal digits
//   IFACE     := 1..15 printable ASCII characters other than '#', '(' and ')'
//   FRAME     := ID '#' ( DATA | ('R'|'r') LEN? | '#' FLAGS DATA )
//   ID        := 3 hex digits (11-bit, <= 0x7FF) | 8 hex digits (29-bit, or an
//                error frame when only CAN_ERR_FLAG 0x20000000 is set above 29 bits)
//   DATA      := ( '.'? HEXBYTE )*   up to 8 bytes (classic) or 64 (FD), never a
//                dangling '.'
//   LEN       := one digit 0..8;  FLAGS := one hex digit
// Hex digits are accepted in either case; format_line writes upper case, as
// can-utils does. Timestamps are integers, never floats.
#pragma once

#include <cstdint>

#include "betamu/hal/can_frame.hpp"

namespace betamu::candump {

/// What parse_line found. Record and Blank are success; the rest name the
/// first error (Line::bad_char / Line::detail say more where noted).
enum class Status : std::uint8_t {
  Record,              ///< a frame line
  Blank,               ///< a blank or '#' comment line
  MissingTimestamp,    ///< no '(' at the start
  TimestampRange,      ///< more than 13 digits of seconds
  NoSeconds,           ///< "(.": no digit of seconds
  ExpectedDot,         ///< no '.' after the seconds
  MicrosDigits,        ///< not exactly 6 fractional digits
  ExpectedParen,       ///< no ')' after the microseconds
  ExpectedSpace,       ///< no white space after the timestamp
  NoInterface,         ///< nothing after the timestamp
  NoInterfaceName,     ///< one token after the timestamp, and it holds '#'
  NoFrame,             ///< nothing after the interface
  InterfaceTooLong,    ///< more than 15 characters
  InterfaceChar,       ///< bad_char in the interface name
  TrailingJunk,        ///< more after the frame (and direction)
  MissingHash,         ///< no '#' after the identifier
  IdDigits,            ///< detail = the identifier's digit count (not 3 or 8)
  IdHexDigit,          ///< bad_char in the identifier
  StdIdRange,          ///< 11-bit identifier > 0x7FF
  ExtIdRange,          ///< 29-bit identifier > 0x1FFFFFFF
  ErrorRemote,         ///< an error frame cannot be a remote frame
  RemoteLength,        ///< bad length after 'R'
  ErrorFd,             ///< an error frame cannot be a CAN FD frame
  FdFlagsMissing,      ///< nothing after "##"
  FdFlagsDigit,        ///< bad_char as the FD flags digit
  DataDanglingDot,     ///< '.' at the end of the data
  DataDoubleDot,       ///< ".." in the data
  DataHexDigit,        ///< bad_char in the data
  DataOddDigits,       ///< an odd number of hex digits
  DataTooLong,         ///< detail = the most bytes allowed (8 or 64)
};

/// One parsed line. iface points into the parsed text.
struct Line {
  std::uint64_t time_us = 0;      ///< "(1700000000.123456)" -> 1700000000123456 us
  const char* iface = nullptr;    ///< the interface name (not NUL-terminated)
  std::uint32_t iface_len = 0;    ///< its length, 1..15
  hal::CanFrame frame;            ///< id without flag bits; extended/remote/fd/flags set
  char direction = '\0';          ///< 'R' received, 'T' transmitted, '\0' not stated
  bool error_frame = false;       ///< CAN_ERR_FLAG set in an 8-digit id: frame.id is the
                                  ///< error class (low 29 bits), frame.extended false
  char bad_char = '\0';           ///< on error: the offending character
  std::uint32_t detail = 0;       ///< on error: a count (see Status)
};

/// The longest line format_line writes for an interface name of at most 15
/// characters: "(" 14 digits (2^64 us) "." 6 ")" " " 15 " " 8 "##" 1 and 128
/// hex digits of data.
inline constexpr std::uint32_t kMaxFormattedLine =
    1u + 14u + 1u + 6u + 1u + 1u + 15u + 1u + 8u + 2u + 1u + 128u;

namespace detail {

constexpr std::uint32_t kErrFlag = 0x20000000u;  // CAN_ERR_FLAG of <linux/can.h>
constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;  // 29-bit identifier
constexpr std::uint32_t kSffMask = 0x7FFu;       // 11-bit identifier
constexpr std::uint32_t kMaxIfaceLen = 15u;      // IFNAMSIZ - 1
constexpr std::uint32_t kMaxSecDigits = 13u;     // (10^13 - 1) s * 10^6 < 2^64 us
constexpr char kHexUpper[] = "0123456789ABCDEF";

/// Character classes (bits), one load per character: kSpace for ' ', '\t',
/// '\r', '\n'; kDigit for '0'..'9'.
constexpr unsigned char kSpace = 1u;
constexpr unsigned char kDigit = 2u;
struct ClassTable {
  unsigned char v[256];
  constexpr ClassTable() : v() {
    for (int i = 0; i < 256; ++i) v[i] = 0;
    v[0x20] = v[0x09] = v[0x0D] = v[0x0A] = kSpace;  // ' ', '\t', '\r', '\n'
    for (int i = '0'; i <= '9'; ++i) v[i] = kDigit;
  }
};
inline constexpr ClassTable kClass{};

inline bool is_space(char c) { return (kClass.v[static_cast<unsigned char>(c)] & kSpace) != 0u; }
inline bool is_digit(char c) { return (kClass.v[static_cast<unsigned char>(c)] & kDigit) != 0u; }

/// Hex digit values by character (-1: not a hex digit): one load per digit.
struct HexTable {
  signed char v[256];
  constexpr HexTable() : v() {
    for (int i = 0; i < 256; ++i) v[i] = -1;
    for (int i = 0; i < 10; ++i) v['0' + i] = static_cast<signed char>(i);
    for (int i = 0; i < 6; ++i) {
      v['A' + i] = static_cast<signed char>(10 + i);
      v['a' + i] = static_cast<signed char>(10 + i);
    }
  }
};
inline constexpr HexTable kHexTable{};

inline int hex_value(char c) { return kHexTable.v[static_cast<unsigned char>(c)]; }

/// DATA into f (f.len set); max_len 8 or 64.
inline Status parse_data(const char* d, std::uint32_t n, std::uint32_t max_len, hal::CanFrame& f,
                         Line& out) {
  // Fast path: pairs of hex digits without separators.
  if ((n & 1u) == 0u && n / 2u <= max_len) {
    std::uint32_t k = 0;
    int bad = 0;
    for (; k < n / 2u; ++k) {
      const int hi = hex_value(d[2u * k]);
      const int lo = hex_value(d[2u * k + 1u]);
      bad |= hi | lo;
      f.data[k] = static_cast<std::uint8_t>((static_cast<unsigned>(hi) << 4) | static_cast<unsigned>(lo));
    }
    if (bad >= 0) {
      f.len = static_cast<std::uint8_t>(k);
      return Status::Record;
    }
  }
  // Otherwise character by character (separators, and the error's cause).
  std::uint32_t i = 0;
  std::uint32_t len = 0;
  while (i < n) {
    if (d[i] == '.') {
      ++i;
      if (i >= n) return Status::DataDanglingDot;
      if (d[i] == '.') return Status::DataDoubleDot;
    }
    const int hi = hex_value(d[i]);
    if (hi < 0) {
      out.bad_char = d[i];
      return Status::DataHexDigit;
    }
    if (i + 1u >= n || d[i + 1u] == '.') return Status::DataOddDigits;
    const int lo = hex_value(d[i + 1u]);
    if (lo < 0) {
      out.bad_char = d[i + 1u];
      return Status::DataHexDigit;
    }
    if (len >= max_len) {
      out.detail = max_len;
      return Status::DataTooLong;
    }
    f.data[len++] = static_cast<std::uint8_t>((hi << 4) | lo);
    i += 2u;
  }
  f.len = static_cast<std::uint8_t>(len);
  return Status::Record;
}

/// "00".."FF": two characters per byte value.
struct HexPairs {
  char c[512];
  constexpr HexPairs() : c() {
    for (int i = 0; i < 256; ++i) {
      c[2 * i] = kHexUpper[i >> 4];
      c[2 * i + 1] = kHexUpper[i & 0xF];
    }
  }
};
inline constexpr HexPairs kHexPairs{};

inline void put(char* out, std::uint32_t cap, std::uint32_t& n, char c) {
  if (n < cap) out[n] = c;
  ++n;
}

inline void put_hex(char* out, std::uint32_t cap, std::uint32_t& n, std::uint32_t v, int digits) {
  for (int i = digits - 1; i >= 0; --i) put(out, cap, n, kHexUpper[(v >> (4 * i)) & 0xFu]);
}

inline void put_decimal(char* out, std::uint32_t cap, std::uint32_t& n, std::uint64_t v,
                        int min_digits) {
  char buf[24];
  int k = 0;
  do {
    buf[k++] = static_cast<char>('0' + static_cast<int>(v % 10u));
    v /= 10u;
  } while (v != 0u && k < 20);
  while (k < min_digits && k < 24) buf[k++] = '0';
  while (k > 0) put(out, cap, n, buf[--k]);
}

}  // namespace detail

/// Parses the frame part alone ("123#1122", "12345678#R", "123##1AABB") into
/// out.frame and out.error_frame (out's other fields untouched unless an
/// error sets bad_char / detail).
inline Status parse_frame(const char* s, std::uint32_t n, Line& out) {
  using namespace detail;
  hal::CanFrame f{};
  bool err = false;
  std::uint32_t hash = 0;
  while (hash < n && s[hash] != '#') ++hash;
  if (hash >= n) return Status::MissingHash;
  if (hash != 3u && hash != 8u) {
    out.detail = hash;
    return Status::IdDigits;
  }
  std::uint32_t id = 0;
  for (std::uint32_t i = 0; i < hash; ++i) {
    const int v = hex_value(s[i]);
    if (v < 0) {
      out.bad_char = s[i];
      return Status::IdHexDigit;
    }
    id = (id << 4) | static_cast<std::uint32_t>(v);
  }
  if (hash == 3u) {
    if (id > kSffMask) return Status::StdIdRange;
  } else if ((id & ~kEffMask) == kErrFlag) {
    err = true;
    id &= kEffMask;
  } else if (id > kEffMask) {
    return Status::ExtIdRange;
  } else {
    f.extended = true;
  }
  f.id = id;
  const char* rest = s + hash + 1u;
  std::uint32_t m = n - hash - 1u;
  if (m > 0u && (rest[0] == 'R' || rest[0] == 'r')) {
    if (err) return Status::ErrorRemote;
    f.remote = true;
    if (m > 1u) {
      if (m != 2u || rest[1] < '0' || rest[1] > '8') return Status::RemoteLength;
      f.len = static_cast<std::uint8_t>(rest[1] - '0');
    }
  } else if (m > 0u && rest[0] == '#') {
    if (err) return Status::ErrorFd;
    f.fd = true;
    if (m < 2u) return Status::FdFlagsMissing;
    const int flags = hex_value(rest[1]);
    if (flags < 0) {
      out.bad_char = rest[1];
      return Status::FdFlagsDigit;
    }
    f.flags = static_cast<std::uint8_t>(flags);
    const Status st = parse_data(rest + 2, m - 2u, 64u, f, out);
    if (st != Status::Record) return st;
  } else {
    const Status st = parse_data(rest, m, 8u, f, out);
    if (st != Status::Record) return st;
  }
  out.frame = f;
  out.error_frame = err;
  return Status::Record;
}

/// The general parser of parse_line (below): every line of the grammar, and
/// the first error of a malformed one. parse_line tries the fast path first.
inline Status parse_line_general(const char* s, std::uint32_t n, Line& out) {
  using namespace detail;
  std::uint32_t b = 0;
  while (b < n && is_space(s[b])) ++b;
  while (n > b && is_space(s[n - 1u])) --n;
  if (b == n || s[b] == '#') return Status::Blank;
  std::uint32_t i = b;
  if (s[i] != '(') return Status::MissingTimestamp;
  ++i;
  std::uint64_t sec = 0;
  std::uint32_t sec_digits = 0;
  while (i < n && is_digit(s[i])) {
    if (++sec_digits > kMaxSecDigits) return Status::TimestampRange;
    sec = sec * 10u + static_cast<std::uint64_t>(s[i] - '0');
    ++i;
  }
  if (sec_digits == 0u) return Status::NoSeconds;
  if (i >= n || s[i] != '.') return Status::ExpectedDot;
  ++i;
  std::uint64_t usec = 0;
  std::uint32_t usec_digits = 0;
  while (i < n && is_digit(s[i]) && usec_digits <= 6u) {
    usec = usec * 10u + static_cast<std::uint64_t>(s[i] - '0');
    ++usec_digits;
    ++i;
  }
  if (usec_digits != 6u) return Status::MicrosDigits;
  if (i >= n || s[i] != ')') return Status::ExpectedParen;
  ++i;
  // Interface token.
  std::uint32_t j = i;
  while (j < n && is_space(s[j])) ++j;
  const bool space_before_iface = j > i;
  const std::uint32_t iface_b = j;
  while (j < n && !is_space(s[j])) ++j;
  const std::uint32_t iface_len = j - iface_b;
  if (iface_len > 0u && !space_before_iface) return Status::ExpectedSpace;
  if (iface_len == 0u) return Status::NoInterface;
  // Frame token. Fast path: a line without a direction field ends with the
  // frame, and parse_frame accepts no white space anywhere in it, so when the
  // rest of the line parses as a frame that is the frame token.
  while (j < n && is_space(s[j])) ++j;
  const std::uint32_t frame_b = j;
  if (frame_b == n) {
    for (std::uint32_t k = 0; k < iface_len; ++k) {
      if (s[iface_b + k] == '#') return Status::NoInterfaceName;
    }
    return Status::NoFrame;
  }
  if (iface_len > kMaxIfaceLen) return Status::InterfaceTooLong;
  for (std::uint32_t k = 0; k < iface_len; ++k) {
    const char c = s[iface_b + k];
    if (c == '#' || c == '(' || c == ')' || c < 0x21 || c > 0x7E) {
      out.bad_char = c;
      return Status::InterfaceChar;
    }
  }
  char direction = '\0';
  if (parse_frame(s + frame_b, n - frame_b, out) != Status::Record) {
    // The token, then an optional direction " R" / " T", then nothing more
    // (trailing white space was trimmed above, so any character left is junk).
    while (j < n && !is_space(s[j])) ++j;
    const std::uint32_t frame_len = j - frame_b;
    while (j < n && is_space(s[j])) ++j;
    if (j < n && (s[j] == 'R' || s[j] == 'T') && (j + 1u == n || is_space(s[j + 1u]))) {
      direction = s[j];
      ++j;
      while (j < n && is_space(s[j])) ++j;
    }
    if (j < n) return Status::TrailingJunk;
    const Status st = parse_frame(s + frame_b, frame_len, out);
    if (st != Status::Record) return st;
  }
  out.time_us = sec * 1000000u + usec;
  out.iface = s + iface_b;
  out.iface_len = iface_len;
  out.direction = direction;
  return Status::Record;
}

namespace detail {

/// Character class of the fast path: 1 for a character an interface name may
/// hold (0x21..0x7E except '#', '(' and ')', as parse_line_general checks).
struct IfaceTable {
  unsigned char v[256];
  constexpr IfaceTable() : v() {
    for (int i = 0; i < 256; ++i) v[i] = (i >= 0x21 && i <= 0x7E && i != '#' && i != '(' && i != ')') ? 1u : 0u;
  }
};
inline constexpr IfaceTable kIfaceTable{};

/// 8 characters as one word, the first in the low byte, whatever the byte
/// order (compilers turn this into one load on a little-endian machine).
inline std::uint64_t load8_le(const char* p) {
  const auto b = [p](int k) { return static_cast<std::uint64_t>(static_cast<unsigned char>(p[k])); };
  return b(0) | (b(1) << 8) | (b(2) << 16) | (b(3) << 24) | (b(4) << 32) | (b(5) << 40) |
         (b(6) << 48) | (b(7) << 56);
}

/// All 8 characters of w (load8_le) are '0'..'9': each byte's high nibble is
/// 3 and adding 6 keeps it 3 (no byte carries into the next: each is at most
/// 0x3F + 6 when the first test holds).
inline bool all_digits8(std::uint64_t w) {
  constexpr std::uint64_t kHigh = 0xF0F0F0F0F0F0F0F0ull;
  constexpr std::uint64_t kThrees = 0x3030303030303030ull;
  return (w & kHigh) == kThrees && ((w + 0x0606060606060606ull) & kHigh) == kThrees;
}

/// The value of 8 decimal digits (all_digits8(w)), the first the most
/// significant: pairs, then quadruples, then the two halves, by multiplies
/// whose partial products do not overlap (each lane holds at most 9999).
inline std::uint32_t value_digits8(std::uint64_t w) {
  w -= 0x3030303030303030ull;
  w = (w * 10u) + (w >> 8);  // each 16-bit lane's low byte: 10 * first + second digit
  w = (((w & 0x000000FF000000FFull) * 0x000F424000000064ull) +   // 100 and 10^6
       (((w >> 16) & 0x000000FF000000FFull) * 0x0000271000000001ull)) >> 32;  // 1 and 10^4
  return static_cast<std::uint32_t>(w);
}

/// Clears f field by field: the stores compile to a few wide ones (a value
/// initialisation of a partly written frame can become a byte-wise string
/// instruction, several times slower).
inline void clear_frame(hal::CanFrame& f) {
  f.id = 0;
  f.len = 0;
  f.extended = false;
  f.remote = false;
  f.fd = false;
  f.flags = 0;
  for (std::uint8_t& b : f.data) b = 0;
}

/// 8 hex digits (load8_le) as 4 bytes, the first two digits the first byte
/// (its low byte); false when a character is not a hex digit. Per byte x,
/// ge(x, c) = bit 7 of x + 0x80 - c (exact while x < 0x80: no carry reaches
/// the next byte), so a digit is ge(x, '0') and not ge(x, '9' + 1), a letter
/// the same on x | 0x20 with 'a' and 'f' + 1.
inline bool hex_bytes8(std::uint64_t w, std::uint32_t& out) {
  constexpr std::uint64_t kOnes = 0x0101010101010101ull;
  constexpr std::uint64_t kHigh = 0x8080808080808080ull;
  if ((w & kHigh) != 0u) return false;
  const std::uint64_t digit = (w + (0x80u - 0x30u) * kOnes) & ~(w + (0x80u - 0x3Au) * kOnes) & kHigh;
  const std::uint64_t y = w | 0x20u * kOnes;
  const std::uint64_t letter = (y + (0x80u - 0x61u) * kOnes) & ~(y + (0x80u - 0x67u) * kOnes) & kHigh;
  if ((digit | letter) != kHigh) return false;
  // Digit values: the low nibble ('a' and 'A' have 1, so letters add 9).
  const std::uint64_t v = (w & 0x0F0F0F0F0F0F0F0Full) + (letter >> 7) * 9u;
  // Byte 2k becomes digit 2k << 4 | digit 2k + 1; then bytes 0, 2, 4, 6 packed.
  std::uint64_t t = ((v << 4) | (v >> 8)) & 0x00FF00FF00FF00FFull;
  t = (t | (t >> 8)) & 0x0000FFFF0000FFFFull;
  t = (t | (t >> 16)) & 0x00000000FFFFFFFFull;
  out = static_cast<std::uint32_t>(t);
  return true;
}

/// A classic data frame's part ("123#11223344", "12345678#", no separators,
/// 11-bit or 29-bit identifier in range, no error flag) into f; false for
/// anything else (which parse_frame then handles, errors included), f
/// clobbered then.
inline bool parse_frame_fast(const char* s, std::uint32_t n, hal::CanFrame& f) {
  std::uint32_t hash = 0;
  if (n >= 4u && s[3] == '#') {
    hash = 3u;
  } else if (n >= 9u && s[8] == '#') {
    hash = 8u;
  } else {
    return false;
  }
  const std::uint32_t m = n - hash - 1u;
  if ((m & 1u) != 0u || m > 16u) return false;  // odd, too long, or 'R' / '#' forms
  std::uint32_t id = 0;
  int bad = 0;
  for (std::uint32_t i = 0; i < hash; ++i) {
    const int v = hex_value(s[i]);
    bad |= v;
    id = (id << 4) | (static_cast<std::uint32_t>(v) & 0xFu);
  }
  if (bad < 0) return false;
  if (hash == 3u ? id > kSffMask : id > kEffMask) return false;  // range errors, error frames
  // The 8 classic bytes, zero beyond the length: 4 bytes per 8 digits, then pairs.
  const char* d = s + hash + 1u;
  std::uint32_t bytes[2] = {0u, 0u};
  std::uint32_t k = 0;
  for (; k + 8u <= m; k += 8u) {
    if (!hex_bytes8(load8_le(d + k), bytes[k / 8u])) return false;
  }
  for (; k < m; k += 2u) {
    const int hi = hex_value(d[k]);
    const int lo = hex_value(d[k + 1u]);
    bad |= hi | lo;
    bytes[k / 8u] |= ((static_cast<std::uint32_t>(hi) & 0xFu) << 4 | (static_cast<std::uint32_t>(lo) & 0xFu))
                     << (4u * (k % 8u));
  }
  if (bad < 0) return false;
  f.id = id;
  f.len = static_cast<std::uint8_t>(m / 2u);
  f.extended = hash == 8u;
  f.remote = false;
  f.fd = false;
  f.flags = 0;
  for (std::uint32_t b = 0; b < 8u; ++b) f.data[b] = static_cast<std::uint8_t>(bytes[b / 4u] >> (8u * (b % 4u)));
  for (std::uint32_t b = 8; b < sizeof f.data; ++b) f.data[b] = 0;
  return true;
}

/// The fast path of parse_line: the lines candump -L and betamu write,
/// "(" 10 digits "." 6 digits ") " IFACE " " classic data frame, then only
/// white space. True with out set as parse_line_general would; false for
/// any other line (parse_line_general then decides; out.frame may be
/// clobbered then, the general parser sets it again).
inline bool parse_line_fast(const char* s, std::uint32_t n, Line& out) {
  // The shortest such line: "(" 10 "." 6 ")" " " 1 " " "123#" = 25 characters.
  if (n < 25u || s[0] != '(' || s[11] != '.' || s[18] != ')' || s[19] != ' ') return false;
  const std::uint64_t sec_hi = load8_le(s + 1);  // the first 8 of the 10 digits of seconds
  // The 6 digits of microseconds behind two '0's (the word of s[12..19] moved up 2 bytes).
  const std::uint64_t usec_w = (load8_le(s + 12) << 16) | 0x3030u;
  const unsigned d9 = static_cast<unsigned>(static_cast<unsigned char>(s[9])) - '0';
  const unsigned d10 = static_cast<unsigned>(static_cast<unsigned char>(s[10])) - '0';
  if (!all_digits8(sec_hi) || !all_digits8(usec_w) || d9 > 9u || d10 > 9u) return false;
  std::uint32_t k = 20;
  while (k < n && k < 20u + kMaxIfaceLen + 1u && kIfaceTable.v[static_cast<unsigned char>(s[k])] != 0u) ++k;
  const std::uint32_t iface_len = k - 20u;
  if (iface_len == 0u || iface_len > kMaxIfaceLen || k + 1u >= n || s[k] != ' ') return false;
  const std::uint32_t frame_b = k + 1u;
  std::uint32_t e = n;
  while (e > frame_b && is_space(s[e - 1u])) --e;
  if (!parse_frame_fast(s + frame_b, e - frame_b, out.frame)) return false;
  out.error_frame = false;
  out.time_us = (static_cast<std::uint64_t>(value_digits8(sec_hi)) * 100u + d9 * 10u + d10) * 1000000u +
                value_digits8(usec_w);
  out.iface = s + 20;
  out.iface_len = iface_len;
  out.direction = '\0';
  return true;
}

}  // namespace detail

/// Parses one line of n characters (a trailing "\r" or "\n" and surrounding
/// white space are ignored). Record: out holds the frame; Blank: a blank or
/// comment line; anything else: the line is malformed. The lines betamu and
/// candump -L write take a fast path (detail::parse_line_fast, the same
/// result); every other line, and every error, parse_line_general.
inline Status parse_line(const char* s, std::uint32_t n, Line& out) {
  if (detail::parse_line_fast(s, n, out)) return Status::Record;
  return parse_line_general(s, n, out);
}

namespace detail {

/// Unchecked writers for the fast path (the caller guarantees the room).
inline char* put_hex_fast(char* p, std::uint32_t v, int digits) {
  for (int i = digits - 1; i >= 0; --i) *p++ = kHexUpper[(v >> (4 * i)) & 0xFu];
  return p;
}

/// "00".."99".
struct DecPairs {
  char c[200];
  constexpr DecPairs() : c() {
    for (int i = 0; i < 100; ++i) {
      c[2 * i] = static_cast<char>('0' + i / 10);
      c[2 * i + 1] = static_cast<char>('0' + i % 10);
    }
  }
};
inline constexpr DecPairs kDecPairs{};

/// v in decimal, at least min_digits (zero-padded, min_digits <= 20), two
/// digits per division.
inline char* put_decimal_fast(char* p, std::uint64_t v, int min_digits) {
  char buf[24];
  int k = 24;
  while (v >= 100u) {
    const auto r = static_cast<unsigned>(v % 100u);
    v /= 100u;
    buf[--k] = kDecPairs.c[2u * r + 1u];
    buf[--k] = kDecPairs.c[2u * r];
  }
  if (v >= 10u) {
    buf[--k] = kDecPairs.c[2u * v + 1u];
    buf[--k] = kDecPairs.c[2u * v];
  } else {
    buf[--k] = static_cast<char>('0' + static_cast<int>(v));
  }
  while (24 - k < min_digits && k > 4) buf[--k] = '0';
  while (k < 24) *p++ = buf[k++];
  return p;
}

/// v (0..99) as two digits.
inline char* put_pair_fast(char* p, std::uint32_t v) {
  p[0] = kDecPairs.c[2u * v];
  p[1] = kDecPairs.c[2u * v + 1u];
  return p + 2;
}

/// v (below 10^8) as exactly 8 digits: four pairs from 32-bit divisions by
/// constants (multiplications), no 64-bit division loop.
inline char* put_digits8_fast(char* p, std::uint32_t v) {
  const std::uint32_t hi = v / 10000u;
  const std::uint32_t lo = v % 10000u;
  p = put_pair_fast(p, hi / 100u);
  p = put_pair_fast(p, hi % 100u);
  p = put_pair_fast(p, lo / 100u);
  return put_pair_fast(p, lo % 100u);
}

/// "(SECONDS.MICROS)" of time_us: the seconds in at least 10 digits
/// (zero-padded), the microseconds in 6, as put_decimal_fast writes them;
/// room for 1 + 14 + 1 + 6 + 1 characters. Returns the end.
inline char* put_time_fast(char* p, std::uint64_t time_us) {
  const std::uint64_t sec = time_us / 1000000u;
  const auto usec = static_cast<std::uint32_t>(time_us % 1000000u);
  *p++ = '(';
  if (sec <= 0xFFFFFFFFull) {  // every date to 2106: 32-bit division (one udiv on a
    // Cortex-M, where the 64-bit one below is a libgcc call of about 50 instructions)
    const auto sec32 = static_cast<std::uint32_t>(sec);
    p = put_pair_fast(p, sec32 / 100000000u);
    p = put_digits8_fast(p, sec32 % 100000000u);
  } else if (sec < 10000000000ull) {  // 10 digits: every date from 1970 to 2286
    p = put_pair_fast(p, static_cast<std::uint32_t>(sec / 100000000u));
    p = put_digits8_fast(p, static_cast<std::uint32_t>(sec % 100000000u));
  } else {
    p = put_decimal_fast(p, sec, 10);
  }
  *p++ = '.';
  p = put_pair_fast(p, usec / 10000u);
  p = put_pair_fast(p, usec / 100u % 100u);
  p = put_pair_fast(p, usec % 100u);
  *p++ = ')';
  return p;
}

/// 4 bytes (b's low byte the first) as 8 upper-case hex digits, the first
/// byte's high nibble in the result's low byte: the bytes spread to every
/// other byte, the nibbles split into the two halves of each, then '0' added
/// to each and 7 more where the nibble is 10 or above (bit 4 of nibble + 6).
inline std::uint64_t hex_chars8(std::uint32_t b) {
  std::uint64_t y = b;
  y = (y | (y << 16)) & 0x0000FFFF0000FFFFull;
  y = (y | (y << 8)) & 0x00FF00FF00FF00FFull;  // byte k of b in byte 2k
  const std::uint64_t n = ((y >> 4) & 0x000F000F000F000Full) | ((y & 0x000F000F000F000Full) << 8);
  const std::uint64_t letters = ((n + 0x0606060606060606ull) >> 4) & 0x0101010101010101ull;
  return n + 0x3030303030303030ull + letters * 7u;
}

/// w's 8 bytes to p, the low byte first (one store on a little-endian machine).
inline char* store8_le(char* p, std::uint64_t w) {
  for (int k = 0; k < 8; ++k) p[k] = static_cast<char>((w >> (8 * k)) & 0xFFu);
  return p + 8;
}

/// The frame part into p (room for 8 + 2 + 1 + 128 characters); returns the end.
inline char* put_frame_fast(char* p, const hal::CanFrame& f, bool error_frame) {
  if (error_frame) {
    p = put_hex_fast(p, (f.id & kEffMask) | kErrFlag, 8);
  } else if (f.extended) {
    p = put_hex_fast(p, f.id & kEffMask, 8);
  } else {
    p = put_hex_fast(p, f.id & kSffMask, 3);
  }
  *p++ = '#';
  if (f.remote && !f.fd) {
    *p++ = 'R';
    if (f.len != 0u && f.len <= 8u) *p++ = static_cast<char>('0' + f.len);
    return p;
  }
  std::uint32_t len = f.len;
  if (f.fd) {
    *p++ = '#';
    *p++ = kHexUpper[f.flags & 0xFu];
    if (len > 64u) len = 64u;
  } else if (len > 8u) {
    len = 8u;
  }
  std::uint32_t k = 0;
  for (; k + 4u <= len; k += 4u) {
    const std::uint8_t* d = f.data + k;  // constant offsets: one load on a little-endian machine
    const std::uint32_t b = static_cast<std::uint32_t>(d[0]) | static_cast<std::uint32_t>(d[1]) << 8 |
                            static_cast<std::uint32_t>(d[2]) << 16 | static_cast<std::uint32_t>(d[3]) << 24;
    p = store8_le(p, hex_chars8(b));
  }
  for (; k < len; ++k) {
    *p++ = kHexPairs.c[2u * f.data[k]];
    *p++ = kHexPairs.c[2u * f.data[k] + 1u];
  }
  return p;
}

inline std::uint32_t copy_out(const char* tmp, std::uint32_t n, char* out, std::uint32_t cap) {
  const std::uint32_t m = n < cap ? n : cap;
  for (std::uint32_t k = 0; k < m; ++k) out[k] = tmp[k];
  return n;
}

}  // namespace detail

/// Formats the frame part alone, as can-utils' sprint_canframe does without
/// separators: 3 hex digits for 11-bit ids, 8 for 29-bit and error frames,
/// "R" or "R<len>" for remote frames, "##<flags>" for FD, upper-case hex; len
/// clamped to 8 (classic) or 64 (FD). Returns the length; at most cap
/// characters are written (a return value above cap: it did not fit).
inline std::uint32_t format_frame(const hal::CanFrame& f, bool error_frame, char* out,
                                  std::uint32_t cap) {
  constexpr std::uint32_t kMaxFrame = 8u + 2u + 1u + 128u;
  if (cap >= kMaxFrame) {  // straight into out when it surely fits
    return static_cast<std::uint32_t>(detail::put_frame_fast(out, f, error_frame) - out);
  }
  char tmp[kMaxFrame];
  const char* end = detail::put_frame_fast(tmp, f, error_frame);
  return detail::copy_out(tmp, static_cast<std::uint32_t>(end - tmp), out, cap);
}

/// Formats a record as candump -L writes it (no newline):
/// "(1700000000.123456) vcan0 123#1122334455667788". Returns the length; at
/// most cap characters are written (a return value above cap: it did not
/// fit, out holds the line cut at cap).
inline std::uint32_t format_line(std::uint64_t time_us, const char* iface, std::uint32_t iface_len,
                                 const hal::CanFrame& f, bool error_frame, char* out,
                                 std::uint32_t cap) {
  using namespace detail;
  const std::uint32_t need = kMaxFormattedLine - kMaxIfaceLen + iface_len;
  char tmp[kMaxFormattedLine];
  // Straight into out when it surely fits, else through tmp (the interface
  // name is then cut at 15 characters in tmp and the rest written after it).
  char* p = cap >= need ? out : tmp;
  char* const begin = p;
  p = put_time_fast(p, time_us);
  *p++ = ' ';
  if (begin == out) {
    for (std::uint32_t k = 0; k < iface_len; ++k) *p++ = iface[k];
    *p++ = ' ';
    p = put_frame_fast(p, f, error_frame);
    return static_cast<std::uint32_t>(p - begin);
  }
  // Slow path: the prefix from tmp, then the name and frame with checks.
  std::uint32_t n = static_cast<std::uint32_t>(p - begin);
  copy_out(tmp, n, out, cap);
  for (std::uint32_t k = 0; k < iface_len; ++k) put(out, cap, n, iface[k]);
  put(out, cap, n, ' ');
  char ftmp[8u + 2u + 1u + 128u];
  const char* fend = put_frame_fast(ftmp, f, error_frame);
  const auto m = static_cast<std::uint32_t>(fend - ftmp);
  for (std::uint32_t k = 0; k < m; ++k) put(out, cap, n, ftmp[k]);
  return n;
}

/// The part of format_line before the frame, "(1700000000.123456) vcan0 ":
/// format_line is this followed by format_frame (a writer of several frames
/// of one time formats it once). Returns the length; at most cap characters
/// are written (a return value above cap: it did not fit).
inline std::uint32_t format_line_prefix(std::uint64_t time_us, const char* iface,
                                        std::uint32_t iface_len, char* out, std::uint32_t cap) {
  using namespace detail;
  char tmp[1u + 14u + 1u + 6u + 1u + 1u];
  char* p = put_time_fast(tmp, time_us);
  *p++ = ' ';
  std::uint32_t n = copy_out(tmp, static_cast<std::uint32_t>(p - tmp), out, cap);
  for (std::uint32_t k = 0; k < iface_len; ++k) put(out, cap, n, iface[k]);
  put(out, cap, n, ' ');
  return n;
}

}  // namespace betamu::candump
