# Loopback CAN driver: an in-memory bus shared by several nodes of one process
# (the HAL CAN interface without hardware), for unit tests and the host's
# loop tests. Host only.
if(BETAMU_ECU)
  return()
endif()
add_library(betamu_loopback_can STATIC src/loopback_can.cpp)
target_include_directories(betamu_loopback_can PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_loopback_can PUBLIC betamu_hal PRIVATE betamu_firmware_flags)
