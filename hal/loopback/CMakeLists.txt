# In-memory HAL backend for unit tests and deterministic replay: a CAN bus
# shared by several nodes in one process, a manual clock and a manual tick.
add_library(betamu_hal_loopback STATIC src/loopback_can.cpp src/manual_tick.cpp)
target_include_directories(betamu_hal_loopback PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_hal_loopback PUBLIC betamu_hal PRIVATE betamu_firmware_flags)
