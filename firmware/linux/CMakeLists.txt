# betamu-linux: the firmware on Linux (SocketCAN, absolute monotonic schedule).
# Linux only: skipped in the ECU build.
if(BETAMU_ECU)
  return()
endif()

# The loop itself (backend-neutral: HAL CanBus, PeriodicTick, Clock).
add_library(betamu_linux_loop STATIC src/linux_loop.cpp)
target_include_directories(betamu_linux_loop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_linux_loop PUBLIC betamu_task betamu_hal PRIVATE betamu_firmware_flags)

add_executable(betamu-linux src/main.cpp)
target_link_libraries(betamu-linux PRIVATE betamu_linux_loop betamu_socketcan betamu_hal_linux
                      betamu_config CLI11::CLI11 betamu_version betamu_host_flags)
