#include "candump_reader.hpp"

#include <cstring>

#include "semihosting.hpp"

namespace betamu::ecu {

bool SemihostLineReader::fill() {
  if (eof_) return false;
  // Keep the unread tail at the front.
  std::uint32_t k = 0;
  for (std::uint32_t j = pos_; j < len_; ++j) buf_[k++] = buf_[j];
  len_ = k;
  pos_ = 0;
  const int r = semihost_read(fd_, buf_ + len_, static_cast<std::uint32_t>(sizeof(buf_)) - len_);
  if (r < 0) {
    error_ = true;
    eof_ = true;
    return false;
  }
  if (r == 0) {
    eof_ = true;
    return false;
  }
  len_ += static_cast<std::uint32_t>(r);
  return true;
}

bool SemihostLineReader::next(char* line, std::uint32_t cap, std::uint32_t& n) {
  n = 0;
  bool any = false;
  bool cut = false;
  // Bounded: each pass consumes a byte or refills (the buffer is finite and
  // so is the file); a line ends at '\n' or at end of file.
  for (;;) {
    if (pos_ >= len_ && !fill()) break;
    const char c = buf_[pos_++];
    any = true;
    if (c == '\n') break;
    if (c == '\r') continue;
    if (n + 1u < cap) {
      line[n++] = c;
    } else {
      cut = true;
    }
  }
  if (cut) ++too_long_;
  if (cap > 0u) line[n < cap ? n : cap - 1u] = '\0';
  return any;
}

void SemihostWriter::write(const char* s, std::uint32_t n) {
  if (len_ + n > sizeof(buf_)) ok_ = flush() && ok_;
  // One memcpy of what fits (a byte loop with the bound check cost about
  // 8 instructions a byte, 1 200 per control step: tools/ecu-profile).
  const std::uint32_t room = static_cast<std::uint32_t>(sizeof(buf_)) - len_;
  const std::uint32_t m = n < room ? n : room;
  std::memcpy(buf_ + len_, s, m);
  len_ += m;
}

bool SemihostWriter::flush() {
  if (len_ == 0u) return ok_;
  if (!semihost_write_file(fd_, buf_, len_)) ok_ = false;
  len_ = 0;
  return ok_;
}

}  // namespace betamu::ecu
