// dbc-dump DBC: the project's own DBC reader (betamu::canlog::read_dbc) on
// DBC, printed as JSON on stdout, for the comparison with an independent
// reader (dbc_canmatrix.py, python3-canmatrix). dbc-dump --frame-table: the
// firmware's frame table (frame_table.hpp: name, id, DLC, period of every
// input and output frame) instead, to compare with that reader too. Numbers are printed with 17
// significant digits, so a reader that rounds a decimal to the nearest double
// as std::from_chars does prints the same digits. Exit 2 when the file does
// not parse. A test aid; not installed.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "betamu/canlog/dbc.hpp"
#include "betamu/json/json.hpp"
#include "betamu/protocol/frame_table.hpp"
#include "betamu/version/version.hpp"

namespace {


std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  bool frame_table = false;
  CLI::App app{"dbc-dump: a DBC file as the project's DBC reader reads it, as JSON"};
  app.add_option("DBC", path, "the DBC file");
  app.add_flag("--frame-table", frame_table, "print the firmware's frame table instead");
  if (const auto rc = betamu::version::parse_command_line(app, argc, argv, "dbc-dump")) return *rc;
  if (frame_table) {
    std::string o = "[";
    bool first = true;
    const auto row = [&](const char* name, std::uint32_t id, unsigned dlc, std::uint64_t period_us) {
      o += std::string(first ? "" : ",") + "{\"name\":" + betamu::json::quoted(name) + ",\"id\":" + std::to_string(id) +
           ",\"dlc\":" + std::to_string(dlc) + ",\"period_us\":" + std::to_string(period_us) + "}";
      first = false;
    };
    for (const auto& r : betamu::protocol::kRxFrames) row(r.name, r.id, r.dlc, r.period_us);
    for (const auto& r : betamu::protocol::kTxFrames) row(r.name, r.id, r.dlc, r.period_us);
    std::puts((o + "]").c_str());
    return 0;
  }
  if (path.empty()) {
    std::fprintf(stderr, "dbc-dump: DBC is required\nrun dbc-dump --help for usage\n");
    return betamu::version::kExitBadArguments;
  }
  betamu::canlog::Dbc dbc;
  std::string error;
  if (!betamu::canlog::read_dbc(path, dbc, error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  std::string o = "{\"version\":" + betamu::json::quoted(dbc.version) + ",\"comment\":" + betamu::json::quoted(dbc.comment) +
                  ",\"nodes\":[";
  for (std::size_t i = 0; i < dbc.nodes.size(); ++i) o += (i ? "," : "") + betamu::json::quoted(dbc.nodes[i]);
  o += "],\"node_comments\":{";
  for (std::size_t i = 0; i < dbc.node_comments.size(); ++i) {
    o += (i ? "," : "") + betamu::json::quoted(dbc.node_comments[i].first) + ":" + betamu::json::quoted(dbc.node_comments[i].second);
  }
  o += "},\"messages\":[";
  for (std::size_t m = 0; m < dbc.messages.size(); ++m) {
    const betamu::canlog::DbcMessage& msg = dbc.messages[m];
    o += std::string(m ? "," : "") + "{\"id\":" + std::to_string(msg.id) +
         ",\"extended\":" + (msg.extended ? "true" : "false") + ",\"name\":" + betamu::json::quoted(msg.name) +
         ",\"dlc\":" + std::to_string(msg.dlc) + ",\"transmitter\":" + betamu::json::quoted(msg.transmitter) +
         ",\"comment\":" + betamu::json::quoted(msg.comment) + ",\"signals\":[";
    for (std::size_t k = 0; k < msg.signals.size(); ++k) {
      const betamu::canlog::DbcSignal& s = msg.signals[k];
      o += std::string(k ? "," : "") + "{\"name\":" + betamu::json::quoted(s.name) +
           ",\"multiplex\":" + betamu::json::quoted(s.multiplex) + ",\"start_bit\":" + std::to_string(s.start_bit) +
           ",\"length\":" + std::to_string(s.length) +
           ",\"little_endian\":" + (s.little_endian ? "true" : "false") +
           ",\"signed\":" + (s.is_signed ? "true" : "false") + ",\"factor\":" + number(s.factor) +
           ",\"offset\":" + number(s.offset) + ",\"minimum\":" + number(s.minimum) +
           ",\"maximum\":" + number(s.maximum) + ",\"unit\":" + betamu::json::quoted(s.unit) + ",\"receivers\":[";
      for (std::size_t r = 0; r < s.receivers.size(); ++r) o += (r ? "," : "") + betamu::json::quoted(s.receivers[r]);
      o += "],\"comment\":" + betamu::json::quoted(s.comment) + ",\"values\":{";
      for (std::size_t v = 0; v < s.values.size(); ++v) {
        o += (v ? "," : "") + betamu::json::quoted(std::to_string(s.values[v].first)) + ":" + betamu::json::quoted(s.values[v].second);
      }
      o += "}}";
    }
    o += "]}";
  }
  o += "]}\n";
  std::fputs(o.c_str(), stdout);
  return 0;
}
