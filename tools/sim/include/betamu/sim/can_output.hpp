// The simulator's sensor messages as CAN frames (packed by the shared protocol
// codec, betamu_protocol) and as a candump -L log on vcan0.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "betamu/hal/can_frame.hpp"
#include "betamu/sim/simulator.hpp"

namespace betamu::sim {

/// Packs one message with the codec (counter and CRC from the codec), then
/// applies its deliberate corruption (bad CRC: CRC byte inverted; bad DLC: len 7).
hal::CanFrame to_can_frame(const SensorMessage& m);

/// The messages as timed frames on the log's clock (kEpochUs + send time).
std::vector<hal::TimedCanFrame> to_timed_frames(const std::vector<SensorMessage>& messages);

/// Writes the candump -L log of the messages on interface iface.
void write_candump_log(std::ostream& os, const std::vector<SensorMessage>& messages,
                       const std::string& iface = "vcan0");
bool write_candump_log(const std::string& path, const std::vector<SensorMessage>& messages,
                       std::string& error, const std::string& iface = "vcan0");

}  // namespace betamu::sim
