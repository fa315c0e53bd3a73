#include "semihosting.hpp"

#include <cmath>

namespace betamu::ecu {
namespace {

constexpr std::uint32_t kSysOpen = 0x01u;
constexpr std::uint32_t kSysClose = 0x02u;
constexpr std::uint32_t kSysWrite = 0x05u;
constexpr std::uint32_t kSysRead = 0x06u;
constexpr std::uint32_t kSysGetCmdline = 0x15u;
constexpr std::uint32_t kSysWrite0 = 0x04u;
constexpr std::uint32_t kSysExit = 0x18u;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026u;  // exit status 0
constexpr std::uint32_t kAdpStoppedRunTimeErrorUnknown = 0x20023u;  // exit status 1

std::uint32_t semihost_call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void semihost_write(const char* text) { (void)semihost_call(kSysWrite0, text); }

int semihost_open(const char* path, FileMode mode) {
  std::uint32_t n = 0;
  while (path[n] != '\0' && n < 4096u) ++n;
  const std::uint32_t block[3] = {reinterpret_cast<std::uint32_t>(path),
                                  static_cast<std::uint32_t>(mode), n};
  return static_cast<int>(semihost_call(kSysOpen, block));
}

int semihost_read(int handle, char* buf, std::uint32_t len) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle),
                                  reinterpret_cast<std::uint32_t>(buf), len};
  // SYS_READ returns the number of bytes NOT read.
  const std::uint32_t left = semihost_call(kSysRead, block);
  if (left > len) return -1;
  return static_cast<int>(len - left);
}

bool semihost_write_file(int handle, const char* buf, std::uint32_t len) {
  const std::uint32_t block[3] = {static_cast<std::uint32_t>(handle),
                                  reinterpret_cast<std::uint32_t>(buf), len};
  return semihost_call(kSysWrite, block) == 0u;  // bytes NOT written
}

void semihost_close(int handle) {
  const std::uint32_t block[1] = {static_cast<std::uint32_t>(handle)};
  (void)semihost_call(kSysClose, block);
}

bool semihost_cmdline(char* buf, std::uint32_t len) {
  std::uint32_t block[2] = {reinterpret_cast<std::uint32_t>(buf), len};
  return semihost_call(kSysGetCmdline, block) == 0u;
}

void semihost_exit(bool ok) {
  // On A32/T32 the SYS_EXIT argument is the reason code itself, not a block.
  const std::uint32_t reason = ok ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeErrorUnknown;
  (void)semihost_call(kSysExit, reinterpret_cast<const void*>(reason));
  for (;;) {
    __asm__ volatile("bkpt 0");
  }
}

void Line::put(char c) {
  if (len_ + 1u < sizeof(buf_)) {
    buf_[len_++] = c;
  }
}

Line& Line::str(const char* s) {
  for (std::uint32_t i = 0; s[i] != '\0' && i < sizeof(buf_); ++i) {
    put(s[i]);
  }
  return *this;
}

Line& Line::u64(std::uint64_t v) {
  char digits[20];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + static_cast<int>(v % 10u));
    v /= 10u;
  } while (v != 0u && n < 20);
  while (n > 0) {
    put(digits[--n]);
  }
  return *this;
}

Line& Line::i64(std::int64_t v) {
  if (v < 0) {
    put('-');
    // Two's complement magnitude, well defined for INT64_MIN too.
    return u64(~static_cast<std::uint64_t>(v) + 1u);
  }
  return u64(static_cast<std::uint64_t>(v));
}

Line& Line::fixed(float v, int decimals) {
  if (std::isnan(v)) {
    return str("nan");
  }
  if (std::isinf(v)) {
    return str(v > 0.0f ? "inf" : "-inf");
  }
  if (decimals < 0) {
    decimals = 0;
  }
  if (decimals > 6) {
    decimals = 6;
  }
  std::int32_t scale = 1;
  for (int i = 0; i < decimals; ++i) {
    scale *= 10;
  }
  const float scaled = v * static_cast<float>(scale);
  if (scaled >= 2.0e9f || scaled <= -2.0e9f) {
    return str(v > 0.0f ? "big" : "-big");
  }
  std::int32_t r = static_cast<std::int32_t>(scaled >= 0.0f ? scaled + 0.5f : scaled - 0.5f);
  if (r < 0) {
    put('-');
    r = -r;
  }
  u64(static_cast<std::uint64_t>(r / scale));
  if (decimals > 0) {
    put('.');
    std::int32_t frac = r % scale;
    for (std::int32_t d = scale / 10; d > 0; d /= 10) {
      put(static_cast<char>('0' + frac / d));
      frac %= d;
    }
  }
  return *this;
}

Line& Line::hex(std::uint32_t v, int digits) {
  put('0');
  put('x');
  for (int i = digits - 1; i >= 0; --i) {
    const std::uint32_t nib = (v >> (4 * i)) & 0xFu;
    put(static_cast<char>(nib < 10u ? '0' + nib : 'a' + (nib - 10u)));
  }
  return *this;
}

void Line::flush() {
  put('\n');
  buf_[len_] = '\0';
  semihost_write(buf_);
  len_ = 0;
}

}  // namespace betamu::ecu
