// Receive checks: see ../include/betamu/protocol/rx_check.hpp.
#include "betamu/protocol/rx_check.hpp"
