# Linux HAL backend: CLOCK_MONOTONIC clock and an absolute-schedule periodic
# tick (clock_nanosleep TIMER_ABSTIME). CAN on Linux is drivers/socketcan.
if(BETAMU_ECU)
  return()
endif()
add_library(betamu_hal_linux STATIC src/linux_clock.cpp src/linux_tick.cpp)
target_include_directories(betamu_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_hal_linux PUBLIC betamu_hal PRIVATE betamu_firmware_flags)
