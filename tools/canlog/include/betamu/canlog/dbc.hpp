// A reader for the subset of the DBC format betamu uses (config/can/betamu.dbc):
// VERSION, BU_ (nodes), BO_ (messages), SG_ (signals: name, multiplexing
// indicator, start bit, length, byte order, sign, factor, offset, minimum,
// maximum, unit, receivers), CM_ (comments on the network, nodes, messages
// and signals) and VAL_ (value descriptions). Every other statement (NS_,
// BS_, BA_DEF_, BA_, VAL_TABLE_, ...) is skipped up to its ';' (NS_ and BS_
// to the end of their section).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace betamu::canlog {

struct DbcSignal {
  std::string name;
  std::string multiplex;            ///< "", "M" or "m<N>"
  std::uint32_t start_bit = 0;      ///< DBC start bit (LSB for Intel, MSB for Motorola)
  std::uint32_t length = 0;         ///< bits, 1..64
  bool little_endian = true;        ///< '@1' Intel; '@0' Motorola
  bool is_signed = false;           ///< '-' two's complement; '+' unsigned
  double factor = 1.0;              ///< physical = raw * factor + offset
  double offset = 0.0;
  double minimum = 0.0;
  double maximum = 0.0;
  std::string unit;
  std::vector<std::string> receivers;
  std::string comment;
  std::vector<std::pair<std::int64_t, std::string>> values;  ///< VAL_ descriptions
};

struct DbcMessage {
  std::uint32_t id = 0;       ///< identifier without the extended flag
  bool extended = false;      ///< bit 31 set in the DBC's id
  std::string name;
  std::uint32_t dlc = 0;      ///< bytes
  std::string transmitter;
  std::string comment;
  std::vector<DbcSignal> signals;

  const DbcSignal* find_signal(std::string_view signal_name) const;
};

struct Dbc {
  std::string version;
  std::string comment;              ///< network comment (CM_ "...")
  std::vector<std::string> nodes;   ///< BU_
  std::vector<std::pair<std::string, std::string>> node_comments;
  std::vector<DbcMessage> messages;

  const DbcMessage* find_message(std::uint32_t id, bool extended = false) const;
  const DbcMessage* find_message(std::string_view message_name) const;
};

/// Parses DBC text. On error returns false with error = "LINE: reason".
bool parse_dbc(std::string_view text, Dbc& out, std::string& error);

/// Reads a DBC file. On error returns false with "FILE:LINE: reason" (or
/// "FILE: reason" when it cannot be opened).
bool read_dbc(const std::string& path, Dbc& out, std::string& error);

}  // namespace betamu::canlog
