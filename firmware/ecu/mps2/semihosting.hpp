// Arm semihosting (BKPT 0xAB on ARMv7-M) for the ECU self-test under QEMU:
// console output and the exit status. No newlib stdio: printf would pull in
// the heap and the double-precision formatter, so the image prints through
// this small writer, integers and fixed-point values only.
#pragma once

#include <cstdint>

namespace betamu::ecu {

/// Writes a NUL-terminated string to the host console (SYS_WRITE0).
void semihost_write(const char* text);

/// Ends the program (SYS_EXIT); QEMU exits with 0 when ok, 1 otherwise.
[[noreturn]] void semihost_exit(bool ok);

/// Host file access (SYS_OPEN, SYS_READ, SYS_WRITE, SYS_CLOSE, SYS_FLEN),
/// paths relative to QEMU's working directory. Handles are >= 0; -1 is an
/// error.
enum class FileMode : std::uint32_t { ReadBinary = 1, WriteBinaryTruncate = 5 };
int semihost_open(const char* path, FileMode mode);
/// Bytes read (0 at end of file), or -1.
int semihost_read(int handle, char* buf, std::uint32_t len);
/// True when all len bytes were written.
bool semihost_write_file(int handle, const char* buf, std::uint32_t len);
void semihost_close(int handle);
/// The command line QEMU passes (-semihosting-config arg=...), args joined by
/// spaces, NUL-terminated; false when there is none or it does not fit.
bool semihost_cmdline(char* buf, std::uint32_t len);

/// Line builder with a fixed buffer; flush() writes it out.
class Line {
 public:
  Line& str(const char* s);
  Line& u64(std::uint64_t v);
  Line& i64(std::int64_t v);
  /// Fixed point: v * 10^decimals rounded to an integer (|v| < 2e9 / 10^decimals),
  /// printed with `decimals` digits after the point. Non-finite prints "nan"/"inf".
  Line& fixed(float v, int decimals);
  Line& hex(std::uint32_t v, int digits);
  void flush();

 private:
  void put(char c);
  char buf_[200] = {};
  std::uint32_t len_ = 0;
};

}  // namespace betamu::ecu
