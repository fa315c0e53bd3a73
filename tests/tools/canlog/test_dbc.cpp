// Tests of tools/canlog's DBC reader on small hand-written DBC texts: every
// field of BO_ and SG_, comments, value descriptions, skipped statements, and
// errors with their line numbers.
#include "betamu/canlog/dbc.hpp"

#include <cstdio>
#include <string>
#include <string_view>

#include <CppUTest/TestHarness.h>

using betamu::canlog::Dbc;
using betamu::canlog::DbcMessage;
using betamu::canlog::DbcSignal;
using betamu::canlog::parse_dbc;
using betamu::canlog::read_dbc;

namespace {

const char* kText =
    "VERSION \"1.2\"\n"                                                        // 1
    "\n"                                                                       // 2
    "NS_ :\n"                                                                  // 3
    "\tNS_DESC_\n"                                                             // 4
    "\tCM_\n"                                                                  // 5
    "\n"                                                                       // 6
    "\tBA_\n"                                                                  // 7
    "BS_:\n"                                                                   // 8
    "BU_: ECU1 ECU2  TOOL\n"                                                   // 9
    "BO_ 291 Msg1: 8 ECU1\n"                                                   // 10
    " SG_ Sig_A : 0|12@1- (0.5,-10) [-1034|1013.5] \"m/s\" ECU2,TOOL\n"        // 11
    " SG_ SigB : 7|4@0+ (1,0) [0|15] \"\"  Vector__XXX\n"                      // 12
    " SG_ Mux M : 16|8@1+ (1,0) [0|255] \"\" ECU2\n"                           // 13
    " SG_ MuxedX m3 : 24|8@1+ (1e-3,+2) [0|2.255] \"%\" ECU2\n"                // 14
    "\n"                                                                       // 15
    "BO_ 2147483904 Ext: 64 ECU2\n"                                            // 16
    " SG_ Big : 0|64@1+ (1,0) [0|0] \"\" ECU1\n"                               // 17
    "BA_DEF_ BO_ \"GenMsgCycleTime\" INT 0 65535;\n"                           // 18
    "BA_ \"GenMsgCycleTime\" BO_ 291 10;\n"                                    // 19
    "CM_ \"the network\";\n"                                                   // 20
    "CM_ BU_ ECU1 \"first\";\n"                                                // 21
    "CM_ BO_ 291 \"a message\n"                                                // 22
    "over two lines\";\n"                                                      // 23
    "CM_ SG_ 291 SigB \"four bits; Motorola\";\n"                              // 24
    "VAL_ 291 SigB 0 \"Off\" 1 \"On\" -1 \"Minus\" ;\n"                        // 25
    "VAL_TABLE_ T 1 \"x\" ;\n";                                                // 26

}  // namespace

TEST_GROUP(dbc){};

TEST(dbc, parses_messages_signals_comments_and_values) {
  Dbc d;
  std::string error;
  CHECK_TEXT(parse_dbc(kText, d, error), error.c_str());
  STRCMP_EQUAL("1.2", d.version.c_str());
  UNSIGNED_LONGS_EQUAL(3u, d.nodes.size());
  STRCMP_EQUAL("TOOL", d.nodes[2].c_str());
  STRCMP_EQUAL("the network", d.comment.c_str());
  UNSIGNED_LONGS_EQUAL(1u, d.node_comments.size());
  STRCMP_EQUAL("ECU1", d.node_comments[0].first.c_str());
  STRCMP_EQUAL("first", d.node_comments[0].second.c_str());
  UNSIGNED_LONGS_EQUAL(2u, d.messages.size());

  const DbcMessage* m = d.find_message(0x123);
  CHECK(m != nullptr);
  CHECK(m == d.find_message("Msg1"));
  STRCMP_EQUAL("Msg1", m->name.c_str());
  UNSIGNED_LONGS_EQUAL(8u, m->dlc);
  STRCMP_EQUAL("ECU1", m->transmitter.c_str());
  STRCMP_EQUAL("a message\nover two lines", m->comment.c_str());
  UNSIGNED_LONGS_EQUAL(4u, m->signals.size());

  const DbcSignal* a = m->find_signal("Sig_A");
  CHECK(a != nullptr);
  UNSIGNED_LONGS_EQUAL(0u, a->start_bit);
  UNSIGNED_LONGS_EQUAL(12u, a->length);
  CHECK_TRUE(a->little_endian);
  CHECK_TRUE(a->is_signed);
  DOUBLES_EQUAL(0.5, a->factor, 0.0);
  DOUBLES_EQUAL(-10.0, a->offset, 0.0);
  DOUBLES_EQUAL(-1034.0, a->minimum, 0.0);
  DOUBLES_EQUAL(1013.5, a->maximum, 0.0);
  STRCMP_EQUAL("m/s", a->unit.c_str());
  UNSIGNED_LONGS_EQUAL(2u, a->receivers.size());
  STRCMP_EQUAL("ECU2", a->receivers[0].c_str());
  STRCMP_EQUAL("TOOL", a->receivers[1].c_str());
  CHECK(a->multiplex.empty());

  const DbcSignal* b = m->find_signal("SigB");
  CHECK(b != nullptr);
  UNSIGNED_LONGS_EQUAL(7u, b->start_bit);
  UNSIGNED_LONGS_EQUAL(4u, b->length);
  CHECK_FALSE(b->little_endian);
  CHECK_FALSE(b->is_signed);
  STRCMP_EQUAL("", b->unit.c_str());
  STRCMP_EQUAL("Vector__XXX", b->receivers.at(0).c_str());
  STRCMP_EQUAL("four bits; Motorola", b->comment.c_str());
  UNSIGNED_LONGS_EQUAL(3u, b->values.size());
  LONGS_EQUAL(1, static_cast<long>(b->values[1].first));
  STRCMP_EQUAL("On", b->values[1].second.c_str());
  LONGS_EQUAL(-1, static_cast<long>(b->values[2].first));

  STRCMP_EQUAL("M", m->find_signal("Mux")->multiplex.c_str());
  const DbcSignal* x = m->find_signal("MuxedX");
  STRCMP_EQUAL("m3", x->multiplex.c_str());
  DOUBLES_EQUAL(0.001, x->factor, 0.0);
  DOUBLES_EQUAL(2.0, x->offset, 0.0);
  STRCMP_EQUAL("%", x->unit.c_str());

  const DbcMessage* e = d.find_message(0x100, true);
  CHECK(e != nullptr);
  CHECK(d.find_message(0x100, false) == nullptr);
  CHECK_TRUE(e->extended);
  UNSIGNED_LONGS_EQUAL(64u, e->dlc);
  UNSIGNED_LONGS_EQUAL(64u, e->signals.at(0).length);
  CHECK(d.find_message("Nope") == nullptr);
  CHECK(m->find_signal("Nope") == nullptr);
}

TEST(dbc, errors_name_the_line) {
  struct Bad {
    const char* text;
    const char* error;
  };
  const Bad bad[] = {
      {"BU_: A\n SG_ S : 0|8@1+ (1,0) [0|1] \"\" A\n", "2: SG_ before any BO_"},
      {"BO_ 1 M: 8 A\n SG_ S : 0|8@2+ (1,0) [0|1] \"\" A\n", "2: SG_: byte order must be 0 or 1"},
      {"BO_ 1 M: 8 A\n SG_ S : 0|8@1* (1,0) [0|1] \"\" A\n", "2: SG_: sign must be '+' or '-'"},
      {"BO_ 1 M: 8 A\n\n SG_ S : 60|8@1+ (1,0) [0|1] \"\" A\n",
       "3: SG_: S: does not fit in the message's 8 bytes"},
      {"BO_ 1 M: 8 A\n SG_ S : 0|0@1+ (1,0) [0|1] \"\" A\n", "2: SG_: S: length must be 1..64"},
      {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1;0) [0|1] \"\" A\n", "2: SG_: expected (factor,offset)"},
      {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|1] \"\" A\n SG_ S : 8|8@1+ (1,0) [0|1] \"\" A\n",
       "3: SG_: duplicate signal S in M"},
      {"BO_ 1 M: 8 A\nBO_ 1 N: 8 A\n", "2: BO_: duplicate message id 1"},
      {"BO_ 2048 M: 8 A\n", "1: BO_: 11-bit message id greater than 0x7FF"},
      {"BO_ 1 M: 65 A\n", "1: BO_: message length greater than 64 bytes"},
      {"BO_ 1 M 8 A\n", "1: BO_: expected ':' after the message name"},
      {"BO_ 1 M: 8 A\nCM_ BO_ 2 \"x\";\n", "2: CM_: unknown message 2"},
      {"BO_ 1 M: 8 A\nCM_ SG_ 1 T \"x\";\n", "2: CM_: unknown signal T in M"},
      {"BO_ 1 M: 8 A\nCM_ BO_ 1 \"x\"\n", "3: CM_: missing ';'"},
      {"BO_ 1 M: 8 A\nVAL_ 1 T 0 \"a\" ;\n", "2: VAL_: unknown signal T in M"},
      {"BA_DEF_ BO_ \"x\" INT 0 1\n", "2: BA_DEF_: missing ';'"},
      {"VERSION 1\n", "1: VERSION: expected a quoted string"},
      {"\n\n123\n", "3: expected a keyword"},
      // std::from_chars reads these; a DBC number is finite (an invariant of
      // tests/fuzz/fuzz_dbc.cpp).
      {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (nan,0) [0|1] \"\" A\n", "2: SG_: expected (factor,offset)"},
      {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,-infinity) [0|1] \"\" A\n", "2: SG_: expected (factor,offset)"},
      {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [-inf|1] \"\" A\n", "2: SG_: expected [minimum|maximum]"},
      {"BO_ 1 M: 8 A\n SG_ S : 0|8@1+ (1,0) [0|+INF] \"\" A\n", "2: SG_: expected [minimum|maximum]"},
  };
  for (const Bad& b : bad) {
    Dbc d;
    std::string error;
    CHECK_FALSE_TEXT(parse_dbc(b.text, d, error), b.text);
    STRCMP_EQUAL_TEXT(b.error, error.c_str(), b.text);
  }
}

TEST(dbc, read_dbc_prefixes_the_file_name) {
  Dbc d;
  std::string error;
  const std::string missing = std::string(BETAMU_BINARY_DIR) + "/no-such.dbc";
  CHECK_FALSE(read_dbc(missing, d, error));
  STRCMP_EQUAL((missing + ": cannot open: No such file or directory").c_str(), error.c_str());
  const std::string real = std::string(BETAMU_SOURCE_DIR) + "/config/can/betamu.dbc";
  CHECK_TEXT(read_dbc(real, d, error), error.c_str());
  UNSIGNED_LONGS_EQUAL(11u, d.messages.size());
}

// Every truncation of the real DBC parses or fails with a line number; none
// reads out of bounds (run under the sanitizers).
TEST(dbc, truncations_of_the_real_dbc_never_crash) {
  const std::string path = std::string(BETAMU_SOURCE_DIR) + "/config/can/betamu.dbc";
  std::FILE* f = std::fopen(path.c_str(), "rb");
  CHECK(f != nullptr);
  std::string text;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  std::fclose(f);
  CHECK(text.size() > 1000);
  std::size_t failures = 0;
  for (std::size_t len = 0; len <= text.size(); len += 5) {
    Dbc d;
    std::string error;
    if (!parse_dbc(std::string_view(text).substr(0, len), d, error)) {
      ++failures;
      CHECK(error.find(": ") != std::string::npos);
    }
  }
  CHECK(failures > 0);
}
