// DBC reader: see ../include/betamu/canlog/dbc.hpp.
#include "betamu/canlog/dbc.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

namespace betamu::canlog {
namespace {

constexpr std::uint32_t kExtendedFlag = 0x80000000u;
constexpr std::uint32_t kIdMask = 0x1FFFFFFFu;

bool is_ident_start(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
}
bool is_ident_char(char c) { return is_ident_start(c) || (c >= '0' && c <= '9'); }

class Parser {
 public:
  explicit Parser(std::string_view text) : t_(text) {}

  bool run(Dbc& out, std::string& error) {
    Dbc d;
    DbcMessage* current = nullptr;
    skip_ws();
    while (!eof()) {
      std::string kw;
      if (!ident(kw)) return fail(error, "expected a keyword");
      if (kw == "VERSION") {
        if (!string(d.version)) return fail(error, "VERSION: expected a quoted string");
      } else if (kw == "NS_") {
        if (!accept(':')) return fail(error, "NS_: expected ':'");
        skip_indented_section();
      } else if (kw == "BS_") {
        if (!accept(':')) return fail(error, "BS_: expected ':'");
        skip_line();
      } else if (kw == "BU_") {
        if (!accept(':')) return fail(error, "BU_: expected ':'");
        while (!at_eol()) {
          std::string node;
          if (!ident(node)) return fail(error, "BU_: expected a node name");
          d.nodes.push_back(node);
        }
      } else if (kw == "BO_") {
        DbcMessage m;
        std::uint64_t id = 0, dlc = 0;
        if (!uint(id) || id > 0xFFFFFFFFu) return fail(error, "BO_: expected a message id");
        if (!ident(m.name)) return fail(error, "BO_: expected a message name");
        if (!accept(':')) return fail(error, "BO_: expected ':' after the message name");
        if (!uint(dlc)) return fail(error, "BO_: expected the message length");
        if (dlc > 64) return fail(error, "BO_: message length greater than 64 bytes");
        if (!ident(m.transmitter)) return fail(error, "BO_: expected the transmitter");
        m.extended = (id & kExtendedFlag) != 0u;
        m.id = static_cast<std::uint32_t>(id) & kIdMask;
        m.dlc = static_cast<std::uint32_t>(dlc);
        if (!m.extended && m.id > 0x7FFu)
          return fail(error, "BO_: 11-bit message id greater than 0x7FF");
        if (d.find_message(m.id, m.extended) != nullptr)
          return fail(error, "BO_: duplicate message id " + std::to_string(m.id));
        if (d.find_message(m.name) != nullptr)
          return fail(error, "BO_: duplicate message name " + m.name);
        d.messages.push_back(std::move(m));
        current = &d.messages.back();
      } else if (kw == "SG_") {
        if (current == nullptr) return fail(error, "SG_ before any BO_");
        DbcSignal s;
        std::string reason;
        if (!signal(s, *current, reason)) return fail(error, "SG_: " + reason);
        current->signals.push_back(std::move(s));
      } else if (kw == "CM_") {
        std::string reason;
        if (!comment(d, reason)) return fail(error, "CM_: " + reason);
      } else if (kw == "VAL_") {
        std::string reason;
        if (!values(d, reason)) return fail(error, "VAL_: " + reason);
      } else {
        if (!skip_statement()) return fail(error, kw + ": missing ';'");
      }
      skip_ws();
    }
    out = std::move(d);
    return true;
  }

 private:
  bool fail(std::string& error, const std::string& reason) const {
    error = std::to_string(line_) + ": " + reason;
    return false;
  }

  bool eof() const { return i_ >= t_.size(); }
  char peek() const { return eof() ? '\0' : t_[i_]; }

  void skip_ws() {
    while (!eof() && (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\r' || t_[i_] == '\n')) {
      if (t_[i_] == '\n') ++line_;
      ++i_;
    }
  }
  void skip_inline_ws() {
    while (!eof() && (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\r')) ++i_;
  }
  bool at_eol() {
    skip_inline_ws();
    return eof() || t_[i_] == '\n';
  }
  void skip_line() {
    while (!eof() && t_[i_] != '\n') ++i_;
  }
  // NS_ : followed by indented lines (and blank lines) of symbol names; the
  // section ends before the first line that starts in column 0.
  void skip_indented_section() {
    skip_line();  // rest of the "NS_ :" line; i_ is on its '\n' (or at the end)
    while (!eof()) {
      const std::size_t j = i_ + 1;
      if (j >= t_.size()) return;
      const char c = t_[j];
      if (c != ' ' && c != '\t' && c != '\r' && c != '\n') return;  // '\n' left to skip_ws
      ++i_;  // the '\n'
      ++line_;
      skip_line();
    }
  }

  bool accept(char c) {
    skip_ws();
    if (peek() != c) return false;
    ++i_;
    return true;
  }

  bool ident(std::string& s) {
    skip_ws();
    if (!is_ident_start(peek())) return false;
    const std::size_t b = i_;
    while (!eof() && is_ident_char(t_[i_])) ++i_;
    s.assign(t_.substr(b, i_ - b));
    return true;
  }

  /// One number at the cursor (after white space; a leading '+' when
  /// allow_plus), parsed with std::from_chars; the cursor moves past it.
  template <typename T>
  bool from_chars_here(T& v, bool allow_plus) {
    skip_ws();
    if (allow_plus && peek() == '+') ++i_;
    const char* b = t_.data() + i_;
    const char* e = t_.data() + t_.size();
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc{} || r.ptr == b) return false;
    i_ += static_cast<std::size_t>(r.ptr - b);
    return true;
  }

  bool uint(std::uint64_t& v) { return from_chars_here(v, false); }
  bool integer(std::int64_t& v) { return from_chars_here(v, true); }
  /// A finite decimal number: std::from_chars also reads "nan", "inf" and
  /// "infinity", which are no DBC numbers (a NaN factor decodes every value
  /// of the signal as NaN).
  bool number(double& v) { return from_chars_here(v, true) && std::isfinite(v); }

  bool string(std::string& s) {
    skip_ws();
    if (peek() != '"') return false;
    ++i_;
    s.clear();
    while (!eof() && t_[i_] != '"') {
      if (t_[i_] == '\\' && i_ + 1 < t_.size()) ++i_;
      if (t_[i_] == '\n') ++line_;
      s.push_back(t_[i_]);
      ++i_;
    }
    if (eof()) return false;  // unterminated
    ++i_;
    return true;
  }

  bool skip_statement() {
    bool in_string = false;
    while (!eof()) {
      const char c = t_[i_++];
      if (c == '\n') ++line_;
      if (c == '"') in_string = !in_string;
      if (c == ';' && !in_string) return true;
    }
    return false;
  }

  bool signal(DbcSignal& s, const DbcMessage& m, std::string& reason) {
    if (!ident(s.name)) return (reason = "expected a signal name", false);
    skip_ws();
    if (peek() != ':') {
      if (!ident(s.multiplex) ||
          !(s.multiplex == "M" || (s.multiplex.size() > 1 && s.multiplex[0] == 'm')))
        return (reason = "expected ':' or a multiplexing indicator after " + s.name, false);
    }
    if (!accept(':')) return (reason = "expected ':' after " + s.name, false);
    std::uint64_t start = 0, len = 0;
    if (!uint(start)) return (reason = "expected the start bit", false);
    if (!accept('|')) return (reason = "expected '|' after the start bit", false);
    if (!uint(len)) return (reason = "expected the length", false);
    if (!accept('@')) return (reason = "expected '@' after the length", false);
    const char order = peek();
    if (order != '0' && order != '1') return (reason = "byte order must be 0 or 1", false);
    ++i_;
    const char sign = peek();
    if (sign != '+' && sign != '-') return (reason = "sign must be '+' or '-'", false);
    ++i_;
    if (!accept('(') || !number(s.factor) || !accept(',') || !number(s.offset) || !accept(')'))
      return (reason = "expected (factor,offset)", false);
    if (!accept('[') || !number(s.minimum) || !accept('|') || !number(s.maximum) || !accept(']'))
      return (reason = "expected [minimum|maximum]", false);
    if (!string(s.unit)) return (reason = "expected a quoted unit", false);
    while (!at_eol()) {
      std::string r;
      if (!ident(r)) return (reason = "expected a receiver name", false);
      s.receivers.push_back(r);
      skip_inline_ws();
      if (peek() == ',') ++i_;
    }
    if (len < 1 || len > 64) return (reason = s.name + ": length must be 1..64", false);
    s.start_bit = static_cast<std::uint32_t>(start);
    s.length = static_cast<std::uint32_t>(len);
    s.little_endian = order == '1';
    s.is_signed = sign == '-';
    const std::uint64_t bits = static_cast<std::uint64_t>(m.dlc) * 8u;
    if (s.little_endian ? start + len > bits : start >= bits)
      return (reason = s.name + ": does not fit in the message's " + std::to_string(m.dlc) +
                       " bytes",
              false);
    if (m.find_signal(s.name) != nullptr)
      return (reason = "duplicate signal " + s.name + " in " + m.name, false);
    return true;
  }

  DbcMessage* message_of(Dbc& d, std::uint64_t id) {
    for (DbcMessage& m : d.messages) {
      if (m.id == (static_cast<std::uint32_t>(id) & kIdMask) &&
          m.extended == ((id & kExtendedFlag) != 0u))
        return &m;
    }
    return nullptr;
  }

  DbcSignal* signal_of(DbcMessage& m, const std::string& name) {
    for (DbcSignal& s : m.signals) {
      if (s.name == name) return &s;
    }
    return nullptr;
  }

  bool comment(Dbc& d, std::string& reason) {
    skip_ws();
    std::string text;
    if (peek() == '"') {
      if (!string(d.comment)) return (reason = "unterminated string", false);
    } else {
      std::string kind;
      if (!ident(kind)) return (reason = "expected BU_, BO_, SG_, EV_ or a string", false);
      if (kind == "BU_") {
        std::string node;
        if (!ident(node) || !string(text)) return (reason = "expected a node and a string", false);
        d.node_comments.emplace_back(node, text);
      } else if (kind == "BO_") {
        std::uint64_t id = 0;
        if (!uint(id) || !string(text)) return (reason = "expected a message id and a string", false);
        DbcMessage* m = message_of(d, id);
        if (m == nullptr) return (reason = "unknown message " + std::to_string(id), false);
        m->comment = text;
      } else if (kind == "SG_") {
        std::uint64_t id = 0;
        std::string name;
        if (!uint(id) || !ident(name) || !string(text))
          return (reason = "expected a message id, a signal and a string", false);
        DbcMessage* m = message_of(d, id);
        if (m == nullptr) return (reason = "unknown message " + std::to_string(id), false);
        DbcSignal* s = signal_of(*m, name);
        if (s == nullptr) return (reason = "unknown signal " + name + " in " + m->name, false);
        s->comment = text;
      } else {
        if (!skip_statement()) return (reason = "missing ';'", false);
        return true;
      }
    }
    if (!accept(';')) return (reason = "missing ';'", false);
    return true;
  }

  bool values(Dbc& d, std::string& reason) {
    skip_ws();
    std::uint64_t id = 0;
    if (!(peek() >= '0' && peek() <= '9')) {  // environment variable descriptions
      if (!skip_statement()) return (reason = "missing ';'", false);
      return true;
    }
    std::string name;
    if (!uint(id) || !ident(name)) return (reason = "expected a message id and a signal", false);
    DbcMessage* m = message_of(d, id);
    if (m == nullptr) return (reason = "unknown message " + std::to_string(id), false);
    DbcSignal* s = signal_of(*m, name);
    if (s == nullptr) return (reason = "unknown signal " + name + " in " + m->name, false);
    s->values.clear();
    while (!accept(';')) {
      std::int64_t v = 0;
      std::string text;
      if (!integer(v) || !string(text)) return (reason = "expected value \"description\" pairs and ';'", false);
      s->values.emplace_back(v, text);
    }
    return true;
  }

  std::string_view t_;
  std::size_t i_ = 0;
  std::size_t line_ = 1;
};

}  // namespace

const DbcSignal* DbcMessage::find_signal(std::string_view signal_name) const {
  for (const DbcSignal& s : signals) {
    if (s.name == signal_name) return &s;
  }
  return nullptr;
}

const DbcMessage* Dbc::find_message(std::uint32_t id, bool extended) const {
  for (const DbcMessage& m : messages) {
    if (m.id == id && m.extended == extended) return &m;
  }
  return nullptr;
}

const DbcMessage* Dbc::find_message(std::string_view message_name) const {
  for (const DbcMessage& m : messages) {
    if (m.name == message_name) return &m;
  }
  return nullptr;
}

bool parse_dbc(std::string_view text, Dbc& out, std::string& error) {
  Parser p(text);
  return p.run(out, error);
}

bool read_dbc(const std::string& path, Dbc& out, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    error = path + ": read error";
    return false;
  }
  std::string e;
  if (!parse_dbc(ss.str(), out, e)) {
    error = path + ":" + e;
    return false;
  }
  return true;
}

}  // namespace betamu::canlog
