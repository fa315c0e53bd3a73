// What the start-up code (startup.cpp) measures for the self-test.
#pragma once

#include <cstdint>

namespace betamu::ecu {

/// Bytes reserved for the stack by the linker script.
std::uint32_t stack_size_bytes();
/// Deepest stack use since reset, in bytes, from the paint left by the reset
/// handler (a lower bound; the 256 bytes above the painted area count as used).
std::uint32_t stack_peak_bytes();
/// Paints the stack again below the caller's frame (a 64-byte margin), so
/// that stack_peak_bytes() then measures what runs after the call.
void stack_repaint();

}  // namespace betamu::ecu
