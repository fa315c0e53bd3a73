// The ECU's instantiation of the bxCAN driver (memory-mapped registers); the
// code is in the header so that the host tests run it on the register model.
#include "betamu/drivers/bxcan.hpp"

namespace betamu::drivers::bxcan {

template class Driver<MmioIo>;

}  // namespace betamu::drivers::bxcan
