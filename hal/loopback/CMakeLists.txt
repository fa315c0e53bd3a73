# In-memory HAL platform for unit tests and deterministic replay: a manual
# clock and a manual periodic tick. Its CAN bus is the loopback driver
# (drivers/loopback).
add_library(betamu_hal_loopback STATIC src/manual_tick.cpp)
target_include_directories(betamu_hal_loopback PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_hal_loopback PUBLIC betamu_hal PRIVATE betamu_firmware_flags)
