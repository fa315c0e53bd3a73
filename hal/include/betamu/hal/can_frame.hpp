// A CAN frame as every layer of betamu sees it: HAL backends, the protocol
// codec, the candump log reader and the simulator.
#pragma once

#include <cstdint>

namespace betamu::hal {

/// One classic CAN (or CAN FD) frame, without timestamp.
struct CanFrame {
  std::uint32_t id = 0;      ///< 11-bit or 29-bit identifier (no flag bits)
  std::uint8_t len = 0;      ///< payload length in bytes: 0..8 (classic) or 0..64 (FD)
  bool extended = false;     ///< 29-bit identifier
  bool remote = false;       ///< remote transmission request (no data)
  bool fd = false;           ///< CAN FD frame
  std::uint8_t flags = 0;    ///< CAN FD flags (BRS = 0x01, ESI = 0x02)
  std::uint8_t data[64] = {};
};

/// A received frame with its receive time.
struct TimedCanFrame {
  std::uint64_t time_us = 0;  ///< receive time on the monotonic clock, us
  CanFrame frame;
};

}  // namespace betamu::hal
