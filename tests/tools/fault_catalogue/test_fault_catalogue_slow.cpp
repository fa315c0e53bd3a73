// No plausibility FaultCode (10..15) on any shipped scenario other than the
// fault_* ones (docs/plausibility.md). Slow: every scenario is simulated.
#include <dirent.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "fault_harness.hpp"
// CppUTest last (its leak-detecting new must not meet the standard headers).
#include "CppUTest/TestHarness.h"

TEST_GROUP(fault_catalogue_slow){};

TEST(fault_catalogue_slow, no_plausibility_code_on_the_shipped_scenarios) {
  std::vector<std::string> names;
  DIR* d = opendir((std::string(BETAMU_SOURCE_DIR) + "/config/scenarios").c_str());
  CHECK(d != nullptr);
  while (dirent* e = readdir(d)) {
    std::string n = e->d_name;
    if (n.size() > 5 && n.substr(n.size() - 5) == ".toml" && n.rfind("fault_", 0) != 0) {
      names.push_back(n.substr(0, n.size() - 5));
    }
  }
  closedir(d);
  std::sort(names.begin(), names.end());
  CHECK(names.size() >= 20u);
  for (const std::string& n : names) {
    fault::Base b;
    std::string err;
    CHECK_TEXT(fault::make_base(n, n.find("ground_speed") != std::string::npos, b, err), err.c_str());
    std::uint16_t codes = 0, excluded = 0;
    for (const fault::TickRow& r : b.ref) {
      codes = static_cast<std::uint16_t>(codes | r.active);
      excluded = static_cast<std::uint16_t>(excluded | r.excluded);
    }
    std::printf("%s: codes %s excluded 0x%03x\n", n.c_str(), fault::codes_text(codes).c_str(), excluded);
    UNSIGNED_LONGS_EQUAL_TEXT(0u, excluded, n.c_str());
    UNSIGNED_LONGS_EQUAL_TEXT(0u, codes & 0xFC00u, n.c_str());
  }
}
