# CAN protocol codec (the CAN matrix, CRC, alive counter) and the receive
# checks in front of the control task. Allocation-free; builds for the ECU.
add_library(betamu_protocol STATIC src/can_matrix.cpp src/rx_check.cpp)
target_include_directories(betamu_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_protocol PUBLIC betamu_hal betamu_params PRIVATE betamu_firmware_flags)
