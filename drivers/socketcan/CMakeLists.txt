# SocketCAN driver: the HAL CAN interface on a Linux raw CAN socket (a kernel
# vcan/can interface, or the vcan shim).
if(BETAMU_ECU)
  return()
endif()
add_library(betamu_socketcan STATIC src/socketcan.cpp)
target_include_directories(betamu_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_socketcan PUBLIC betamu_hal PRIVATE betamu_hal_linux betamu_firmware_flags)
