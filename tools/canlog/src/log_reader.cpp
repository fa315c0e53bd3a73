// Reading the CAN logs other tools write: see ../include/betamu/canlog/log_reader.hpp.
#include "betamu/canlog/log_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "betamu/candump/candump_line.hpp"

namespace betamu::canlog {
namespace {

constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;  // 29-bit identifier
constexpr std::uint32_t kSffMask = 0x7FFu;       // 11-bit identifier
/// Bytes read from the file per read() (and inflated per inflate()): large
/// enough that the system call is a small share of a block's parsing.
constexpr std::size_t kBlockBytes = 1u << 16;
/// The line buffer's first size; it doubles up to kMaxLineBytes for a
/// longer line.
constexpr std::size_t kLineBufferBytes = 1u << 18;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

/// The next white-space separated token of s (removed from s).
std::string_view token(std::string_view& s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  std::size_t n = 0;
  while (n < s.size() && !is_space(s[n])) ++n;
  const std::string_view t = s.substr(0, n);
  s.remove_prefix(n);
  return t;
}

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.size() >= prefix.size() && s.substr(0, prefix.size()) == prefix;
}

bool all_digits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// An unsigned number in base 16 or 10 (no sign, no prefix), below `limit`.
bool parse_number(std::string_view s, bool hex, std::uint64_t limit, std::uint64_t& v) {
  if (s.empty() || s.size() > 16) return false;
  v = 0;
  for (char c : s) {
    int d = -1;
    if (c >= '0' && c <= '9') d = c - '0';
    if (hex && c >= 'A' && c <= 'F') d = c - 'A' + 10;
    if (hex && c >= 'a' && c <= 'f') d = c - 'a' + 10;
    if (d < 0) return false;
    v = v * (hex ? 16u : 10u) + static_cast<std::uint64_t>(d);
    if (v > limit) return false;
  }
  return true;
}

/// "12.345678" seconds -> us, digits only (never through a float); more than
/// six decimals are truncated, fewer are padded.
bool parse_seconds(std::string_view s, std::uint64_t& us) {
  const std::size_t dot = s.find('.');
  const std::string_view sec = dot == std::string_view::npos ? s : s.substr(0, dot);
  const std::string_view frac = dot == std::string_view::npos ? std::string_view{} : s.substr(dot + 1);
  if (!all_digits(sec) || sec.size() > 12) return false;
  if (dot != std::string_view::npos && !all_digits(frac)) return false;
  std::uint64_t v = 0;
  for (char c : sec) v = v * 10u + static_cast<std::uint64_t>(c - '0');
  std::uint64_t f = 0;
  for (std::size_t i = 0; i < 6; ++i) {
    f = f * 10u + (i < frac.size() ? static_cast<std::uint64_t>(frac[i] - '0') : 0u);
  }
  us = v * 1000000u + f;
  return true;
}

/// One ASC event: a record (channel: the channel's digits, a view into the line).
struct AscEvent {
  std::uint64_t time_us = 0;
  std::string_view channel;
  hal::CanFrame frame;
  char direction = '\0';
  bool error_frame = false;
};

/// The ASC grammar (see parse_asc_line in the header).
bool parse_asc(std::string_view line, bool hex, bool relative, std::uint64_t& last_us, AscEvent& r,
               bool& is_record, bool& other_event, std::string& reason) {
  is_record = false;
  other_event = false;
  std::string_view s = trim(line);
  const std::string_view t0 = token(s);
  std::uint64_t t_us = 0;
  if (t0.empty() || !parse_seconds(t0, t_us)) {
    return true;  // header, trigger block, comment: not an event
  }
  const std::string_view chan = token(s);
  if (chan == "Start") return true;  // "Start of measurement"
  const std::uint64_t time_us = relative ? last_us + t_us : t_us;
  last_us = time_us;
  r = AscEvent{};
  r.time_us = time_us;
  if (chan == "CANFD") {
    // "<t> CANFD <ch> Rx|Tx <id> ...": kept as an FD record (skipped and
    // counted by the replay); the payload is not needed.
    const std::string_view ch = token(s);
    const std::string_view dir = token(s);
    std::string_view id = token(s);
    if (!all_digits(ch) || (dir != "Rx" && dir != "Tx")) {
      reason = "bad CAN FD event";
      return false;
    }
    const bool ext = !id.empty() && (id.back() == 'x' || id.back() == 'X');
    if (ext) id.remove_suffix(1);
    std::uint64_t v = 0;
    if (!parse_number(id, hex, ext ? kEffMask : kSffMask, v)) {
      reason = "bad CAN FD identifier";
      return false;
    }
    r.channel = ch;
    r.direction = dir == "Rx" ? 'R' : 'T';
    r.frame.id = static_cast<std::uint32_t>(v);
    r.frame.extended = ext;
    r.frame.fd = true;
    is_record = true;
    return true;
  }
  if (!all_digits(chan)) {
    other_event = true;  // e.g. "<t> Statistic: ...", "<t> SV: ..."
    return true;
  }
  r.channel = chan;
  std::string_view id = token(s);
  if (id == "ErrorFrame") {
    r.error_frame = true;
    is_record = true;
    return true;
  }
  const std::string_view dir = token(s);
  if (dir != "Rx" && dir != "Tx") {
    other_event = true;  // a channel event that is not a frame (e.g. a status line)
    return true;
  }
  r.direction = dir == "Rx" ? 'R' : 'T';
  const bool ext = !id.empty() && (id.back() == 'x' || id.back() == 'X');
  if (ext) id.remove_suffix(1);
  std::uint64_t v = 0;
  if (!parse_number(id, hex, ext ? kEffMask : kSffMask, v)) {
    reason = "bad identifier \"" + std::string(id) + "\"";
    return false;
  }
  r.frame.id = static_cast<std::uint32_t>(v);
  r.frame.extended = ext;
  const std::string_view kind = token(s);
  if (kind != "d" && kind != "r") {
    reason = "expected 'd' or 'r' after the direction";
    return false;
  }
  const std::string_view dlc_text = token(s);
  std::uint64_t dlc = 0;
  if (!dlc_text.empty() && !parse_number(dlc_text, true, 8, dlc)) {
    reason = "bad DLC \"" + std::string(dlc_text) + "\" (0..8 expected)";
    return false;
  }
  if (kind == "r") {
    r.frame.remote = true;
    r.frame.len = static_cast<std::uint8_t>(dlc);
  } else {
    if (dlc_text.empty()) {
      reason = "missing DLC";
      return false;
    }
    r.frame.len = static_cast<std::uint8_t>(dlc);
    for (std::uint64_t i = 0; i < dlc; ++i) {
      std::uint64_t b = 0;
      const std::string_view byte = token(s);
      if (!parse_number(byte, hex, 0xFF, b)) {
        reason = byte.empty() ? "fewer data bytes than the DLC" : "bad data byte \"" + std::string(byte) + "\"";
        return false;
      }
      r.frame.data[i] = static_cast<std::uint8_t>(b);
    }
    // Anything after the data (Vector's "Length = ... BitCount = ...",
    // python-can's flags) is informational.
  }
  is_record = true;
  return true;
}

std::string errno_text() { return std::strerror(errno); }

}  // namespace

std::string asc_channel_name(std::string_view channel) { return "ch" + std::string(channel); }

bool parse_asc_line(std::string_view line, bool hex, bool relative, std::uint64_t& last_us,
                    LogRecord& out, bool& is_record, bool& other_event, std::string& reason) {
  AscEvent e;
  if (!parse_asc(line, hex, relative, last_us, e, is_record, other_event, reason)) return false;
  if (!is_record) return true;
  LogRecord r;
  r.time_us = e.time_us;
  r.iface = asc_channel_name(e.channel);
  r.frame = e.frame;
  r.direction = e.direction;
  r.error_frame = e.error_frame;
  out = std::move(r);
  return true;
}

bool VectorRecordSource::next(RecordView& out) {
  if (pos_ >= records_.size()) return false;
  const LogRecord& r = records_[pos_++];
  out.time_us = r.time_us;
  out.iface = r.iface;
  out.frame = r.frame;
  out.direction = r.direction;
  out.error_frame = r.error_frame;
  return true;
}

// ---- LogReader -----------------------------------------------------------------

struct LogReader::Impl {
  ~Impl() {
    if (gz_init) inflateEnd(&z);
    if (fd >= 0) ::close(fd);
  }

  // Input: a file descriptor or memory.
  std::string name;       ///< for messages: the path or "<stdin>"
  std::string path_hint;  ///< the path in the BLF message
  int fd = -1;
  const char* mem = nullptr;
  std::size_t mem_size = 0;
  std::size_t mem_pos = 0;
  bool in_eof = false;

  // gzip.
  bool gzip = false;
  bool gz_init = false;
  bool gz_member_done = false;  ///< the last member ended (Z_STREAM_END)
  z_stream z{};
  std::vector<char> inbuf;      ///< compressed bytes (file input)

  // Lines.
  std::vector<char> buf;
  std::size_t pos = 0;
  std::size_t end = 0;
  bool eof = false;
  std::uint64_t line_no = 0;

  // Records.
  LogReadOptions options;
  LogReadInfo info;
  bool format_known = false;
  bool asc_hex = true;
  bool asc_relative = false;
  std::uint64_t asc_last_us = 0;
  std::string asc_iface;       ///< "ch<N>" of the last ASC record (capacity reused)
  std::string last_iface;      ///< the interface of the last record (the fast path)
  candump::Line parsed;        ///< the candump grammar's result (reused: no initialisation per line)
  bool finished = false;       ///< the end-of-log check ran
  std::string error;
  std::string reason;          ///< scratch for parse errors (capacity reused)

  bool fail(std::string message) {
    error = std::move(message);
    return false;
  }

  bool fail_line(const std::string& why) {
    return fail(name + ":" + std::to_string(line_no) + ": " + why);
  }

  /// Raw (possibly compressed) bytes into dst; 0 at the end; -1 on error.
  long read_raw(char* dst, std::size_t cap) {
    if (in_eof) return 0;
    if (fd < 0) {
      const std::size_t n = std::min(cap, mem_size - mem_pos);
      std::memcpy(dst, mem + mem_pos, n);
      mem_pos += n;
      if (n == 0) in_eof = true;
      return static_cast<long>(n);
    }
    for (;;) {
      const ssize_t n = ::read(fd, dst, cap);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        fail(name + ": read error: " + errno_text());
        return -1;
      }
      if (n == 0) in_eof = true;
      return static_cast<long>(n);
    }
  }

  /// Decoded bytes into dst; 0 at the end; -1 on error.
  long read_decoded(char* dst, std::size_t cap) {
    if (!gzip) return read_raw(dst, cap);
    for (;;) {
      if (z.avail_in == 0 && !in_eof) {
        if (fd < 0) {
          // Memory: inflate straight from it.
          const std::size_t n = std::min(kBlockBytes, mem_size - mem_pos);
          z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(mem + mem_pos));
          z.avail_in = static_cast<uInt>(n);
          mem_pos += n;
          if (n == 0) in_eof = true;
        } else {
          const long n = read_raw(inbuf.data(), inbuf.size());
          if (n < 0) return -1;
          z.next_in = reinterpret_cast<Bytef*>(inbuf.data());
          z.avail_in = static_cast<uInt>(n);
        }
      }
      if (gz_member_done) {
        if (z.avail_in == 0 && in_eof) return 0;  // the end, after a whole member
        if (z.avail_in == 0) continue;
        // A further gzip member follows (cat a.gz b.gz).
        if (inflateReset(&z) != Z_OK) {
          fail(name + ": bad or truncated gzip data");
          return -1;
        }
        gz_member_done = false;
      }
      if (z.avail_in == 0 && in_eof) {
        fail(name + ": bad or truncated gzip data");
        return -1;
      }
      z.next_out = reinterpret_cast<Bytef*>(dst);
      z.avail_out = static_cast<uInt>(cap);
      const int rc = inflate(&z, Z_NO_FLUSH);
      const std::size_t produced = cap - z.avail_out;
      if (rc == Z_STREAM_END) {
        gz_member_done = true;
      } else if (rc != Z_OK && !(rc == Z_BUF_ERROR && z.avail_in == 0)) {
        fail(name + ": bad or truncated gzip data");
        return -1;
      }
      if (produced > 0) return static_cast<long>(produced);
    }
  }

  /// Appends decoded bytes to buf; false on error.
  bool fill() {
    if (pos > 0) {
      std::memmove(buf.data(), buf.data() + pos, end - pos);
      end -= pos;
      pos = 0;
    }
    if (end == buf.size()) {
      if (buf.size() >= kMaxLineBytes) {
        ++line_no;
        return fail_line("line longer than " + std::to_string(kMaxLineBytes) + " bytes");
      }
      buf.resize(std::min(buf.size() * 2, kMaxLineBytes));
    }
    const long n = read_decoded(buf.data() + end, buf.size() - end);
    if (n < 0) return false;
    if (n == 0) eof = true;
    end += static_cast<std::size_t>(n);
    return true;
  }

  /// The next line (without '\n'); false at the end or on error.
  bool next_line(std::string_view& line) {
    for (;;) {
      const char* b = buf.data() + pos;
      const void* nl = pos < end ? std::memchr(b, '\n', end - pos) : nullptr;
      if (nl != nullptr) {
        const std::size_t n = static_cast<std::size_t>(static_cast<const char*>(nl) - b);
        line = std::string_view(b, n);
        pos += n + 1;
        ++line_no;
        return true;
      }
      if (eof) {
        if (pos == end) return false;
        line = std::string_view(b, end - pos);
        pos = end;
        ++line_no;
        return true;
      }
      if (!fill()) return false;
    }
  }

  /// Sets up the input after fd / mem were set: gzip and BLF detection.
  bool start() {
    // Plain text in memory needs no more than itself (it grows for gzip).
    std::size_t first = kLineBufferBytes;
    if (fd < 0 && mem_size + 1 < first) first = std::max<std::size_t>(4096, mem_size + 1);
    buf.assign(first, '\0');
    pos = end = 0;
    eof = false;
    // The first raw bytes tell gzip (magic 1F 8B) from text.
    unsigned char magic[2] = {0, 0};
    std::size_t have = 0;
    if (fd < 0) {
      have = std::min<std::size_t>(2, mem_size);
      std::memcpy(magic, mem, have);
    } else {
      while (have < 2) {
        const ssize_t n = ::pread(fd, magic + have, 2 - have, static_cast<off_t>(have));
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) return fail(name + ": read error: " + errno_text());
        if (n == 0) break;
        have += static_cast<std::size_t>(n);
      }
    }
    gzip = have == 2 && magic[0] == 0x1Fu && magic[1] == 0x8Bu;
    info.gzip = gzip;
    if (gzip) {
      if (fd >= 0) inbuf.assign(kBlockBytes, '\0');
      if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) return fail(name + ": zlib initialisation failed");
      gz_init = true;
    }
    // BLF: the decoded data start with "LOGG".
    while (end < 4 && !eof) {
      if (!fill()) return false;
    }
    if (end >= 4 && std::memcmp(buf.data(), "LOGG", 4) == 0) {
      return fail(name +
                  ": BLF (Vector binary logging format) is not supported; convert it to a candump log "
                  "with python3-can (Debian package python3-can): python3 -m can.logconvert " +
                  path_hint + " OUT.log");
    }
    return true;
  }

  bool restart() {
    error.clear();
    in_eof = false;
    mem_pos = 0;
    if (fd >= 0 && ::lseek(fd, 0, SEEK_SET) != 0) return fail(name + ": cannot rewind: " + errno_text());
    if (gzip) {
      z.avail_in = 0;
      z.next_in = nullptr;
      gz_member_done = false;
      if (inflateReset(&z) != Z_OK) return fail(name + ": zlib reset failed");
    }
    pos = end = 0;
    eof = false;
    line_no = 0;
    const LogFormat format = info.format;
    const bool was_gzip = info.gzip;
    info = LogReadInfo{};
    info.format = format;
    info.gzip = was_gzip;
    asc_hex = true;
    asc_relative = false;
    asc_last_us = 0;
    last_iface.clear();
    finished = false;
    return true;
  }

  /// The interface rule at the end of the log.
  bool finish() {
    finished = true;
    if (!error.empty()) return false;
    std::string list;
    for (const std::string& i : info.interfaces) list += (list.empty() ? "" : ", ") + i;
    if (info.more_interfaces) list += ", ...";
    if (options.interface.empty() && info.interfaces.size() > 1) {
      return fail(name + ": frames of " + (info.more_interfaces ? std::string("more than ") : std::string()) +
                  std::to_string(info.interfaces.size()) + " interfaces (" + list +
                  "); select one with --interface NAME");
    }
    if (!options.interface.empty() && info.records == 0 && !info.interfaces.empty()) {
      return fail(name + ": no frames on interface " + options.interface + " (the log has " + list + ")");
    }
    return false;
  }

  void note_interface(std::string_view iface) {
    // The same as the last record's (nearly every record): compared in line,
    // names are at most a few characters (a library memcmp call costs more).
    if (iface.size() == last_iface.size()) {
      std::size_t k = 0;
      while (k < iface.size() && iface[k] == last_iface[k]) ++k;
      if (k == iface.size()) return;
    }
    last_iface.assign(iface.data(), iface.size());
    for (const std::string& i : info.interfaces) {
      if (i == iface) return;
    }
    if (info.interfaces.size() < kMaxListedInterfaces) {
      info.interfaces.emplace_back(iface);
    } else {
      info.more_interfaces = true;
    }
  }

  bool next(RecordView& out) {
    if (!error.empty() || finished) return false;
    std::string_view line;
    while (next_line(line)) {
      if (!format_known) {
        const std::string_view l = trim(line);
        if (l.empty()) continue;
        // An ASC file starts with its header ("date ...", "base ...") or a "//" comment.
        if (starts_with(l, "date ") || starts_with(l, "base ") || starts_with(l, "//")) {
          info.format = LogFormat::Asc;
        }
        format_known = true;
      }
      if (info.format == LogFormat::Candump) {
        candump::Line& l = parsed;
        const candump::Status st =
            candump::parse_line(line.data(), static_cast<std::uint32_t>(line.size()), l);
        if (st == candump::Status::Blank) continue;
        if (st != candump::Status::Record) return fail_line(reason_of(st, l));
        out.time_us = l.time_us;
        out.iface = std::string_view(l.iface, l.iface_len);
        out.frame = l.frame;
        out.direction = l.direction;
        out.error_frame = l.error_frame;
      } else {
        const std::string_view l = trim(line);
        if (starts_with(l, "base ")) {
          std::string_view h = l;
          token(h);
          const std::string_view b = token(h);
          token(h);  // "timestamps"
          const std::string_view ts = token(h);
          if ((b != "hex" && b != "dec") || (ts != "absolute" && ts != "relative")) {
            return fail_line("expected \"base hex|dec timestamps absolute|relative\"");
          }
          asc_hex = b == "hex";
          asc_relative = ts == "relative";
          continue;
        }
        AscEvent e;
        bool is_record = false;
        bool other = false;
        if (!parse_asc(line, asc_hex, asc_relative, asc_last_us, e, is_record, other, reason)) {
          return fail_line(reason);
        }
        if (other) ++info.other_events;
        if (!is_record) continue;
        asc_iface.assign("ch");
        asc_iface.append(e.channel.data(), e.channel.size());
        out.time_us = e.time_us;
        out.iface = asc_iface;
        out.frame = e.frame;
        out.direction = e.direction;
        out.error_frame = e.error_frame;
      }
      note_interface(out.iface);
      if (!options.interface.empty() && out.iface != options.interface) {
        ++info.other_interfaces;
        continue;
      }
      ++info.records;
      return true;
    }
    if (!error.empty()) return false;
    return finish();
  }
};

LogReader::LogReader() : impl_(std::make_unique<Impl>()) {}
LogReader::~LogReader() = default;

namespace {

/// Copies everything readable from src to an unlinked temporary file
/// ($TMPDIR, else /tmp) and returns it positioned at its start; -1 with
/// `error` set on failure.
int spool(int src, const std::string& name, std::string& error) {
  const char* dir = std::getenv("TMPDIR");
  std::string tmpl = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/betamu-log-XXXXXX";
  const int t = ::mkstemp(tmpl.data());
  if (t < 0) {
    error = name + ": cannot create a temporary file in " + tmpl + ": " + errno_text();
    return -1;
  }
  ::unlink(tmpl.c_str());
  std::vector<char> block(kBlockBytes);
  for (;;) {
    const ssize_t n = ::read(src, block.data(), block.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error = name + ": read error: " + errno_text();
      ::close(t);
      return -1;
    }
    if (n == 0) break;
    for (ssize_t done = 0; done < n;) {
      const ssize_t w = ::write(t, block.data() + done, static_cast<std::size_t>(n - done));
      if (w < 0 && errno == EINTR) continue;
      if (w < 0) {
        error = name + ": cannot write the temporary copy: " + errno_text();
        ::close(t);
        return -1;
      }
      done += w;
    }
  }
  if (::lseek(t, 0, SEEK_SET) != 0) {
    error = name + ": cannot rewind the temporary copy: " + errno_text();
    ::close(t);
    return -1;
  }
  return t;
}

}  // namespace

bool LogReader::open(const std::string& path, const LogReadOptions& options) {
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.options = options;
  std::string error;
  if (path == "-") {
    m.name = "<stdin>";
    m.path_hint = "IN.blf";
    // Copied to an unlinked temporary file: the replay reads its input twice.
    m.fd = spool(STDIN_FILENO, m.name, error);
    if (m.fd < 0) return m.fail(error);
    return m.start();
  }
  m.name = path;
  m.path_hint = path;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return m.fail(path + ": cannot open: " + errno_text());
  struct stat st;
  if (::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode)) {
    ::close(fd);
    return m.fail(path + ": is a directory");
  }
  if (::fstat(fd, &st) == 0 && !S_ISREG(st.st_mode)) {
    // A pipe, FIFO or device (e.g. <(zcat x)): copied like standard input.
    m.fd = spool(fd, m.name, error);
    ::close(fd);
    if (m.fd < 0) return m.fail(error);
  } else {
    m.fd = fd;
  }
  return m.start();
}

bool LogReader::open_memory(std::string_view data, const std::string& name, const LogReadOptions& options) {
  impl_ = std::make_unique<Impl>();
  Impl& m = *impl_;
  m.options = options;
  m.name = name;
  m.path_hint = name;
  m.mem = data.data();
  m.mem_size = data.size();
  return m.start();
}

bool LogReader::next(RecordView& out) { return impl_->next(out); }

bool LogReader::rewind() {
  Impl& m = *impl_;
  if (m.fd < 0 && m.mem == nullptr) return m.fail("no log open");
  return m.restart();
}

const std::string& LogReader::error() const { return impl_->error; }
const LogReadInfo& LogReader::info() const { return impl_->info; }
std::uint64_t LogReader::line_number() const { return impl_->line_no; }

bool read_any_log(const std::string& path, const LogReadOptions& options,
                  std::vector<LogRecord>& out, LogReadInfo& info, std::string& error) {
  out.clear();
  LogReader reader;
  if (!reader.open(path, options)) {
    info = reader.info();
    error = reader.error();
    return false;
  }
  RecordView v;
  while (reader.next(v)) {
    LogRecord r;
    r.time_us = v.time_us;
    r.iface.assign(v.iface.data(), v.iface.size());
    r.frame = v.frame;
    r.direction = v.direction;
    r.error_frame = v.error_frame;
    out.push_back(std::move(r));
  }
  info = reader.info();
  if (!reader.error().empty()) {
    error = reader.error();
    out.clear();
    return false;
  }
  return true;
}

}  // namespace betamu::canlog
