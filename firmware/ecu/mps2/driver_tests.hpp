// Self-test cases of the driver-level code (driver_tests.cpp).
#pragma once

#include "ecu_test.hpp"

namespace betamu::ecu {

void test_bxcan_timing(Context& ctx);
void test_spsc_ring(Context& ctx);
void test_candump_line(Context& ctx);

}  // namespace betamu::ecu
