// betamu::json::quoted against RFC 8259's string grammar, by hand.
#include <string>

#include "betamu/json/json.hpp"
// CppUTest last (its leak-detecting new must not meet the standard headers).
#include "CppUTest/TestHarness.h"

TEST_GROUP(json){};

TEST(json, plain_text_is_only_quoted) {
  STRCMP_EQUAL("\"fig4_lane_change\"", betamu::json::quoted("fig4_lane_change").c_str());
  STRCMP_EQUAL("\"\"", betamu::json::quoted("").c_str());
}

TEST(json, quotation_mark_and_reverse_solidus_are_escaped) {
  STRCMP_EQUAL("\"a\\\"b\\\\c\"", betamu::json::quoted("a\"b\\c").c_str());
}

TEST(json, control_characters_become_u_escapes) {
  STRCMP_EQUAL("\"l1\\u000al2\\u0009\\u001f\"", betamu::json::quoted("l1\nl2\t\x1f").c_str());
  const std::string nul(1, '\0');
  STRCMP_EQUAL("\"\\u0000\"", betamu::json::quoted(nul).c_str());
}

TEST(json, utf8_and_del_pass_unchanged) {
  // U+00B5 (micro sign) as UTF-8, and DEL (0x7f), which JSON does not escape.
  STRCMP_EQUAL("\"\xc2\xb5s\x7f\"", betamu::json::quoted("\xc2\xb5s\x7f").c_str());
}
