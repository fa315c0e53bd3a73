# bxCAN driver (STM32F4): the HAL CAN interface on the bxCAN peripheral.
# Built in every preset: the ECU image links it; the host tests run the same
# driver code on a register-level model (tests/drivers/bxcan).
add_library(betamu_bxcan STATIC src/bxcan.cpp)
target_include_directories(betamu_bxcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_bxcan PUBLIC betamu_hal betamu_hal_cortexm PRIVATE betamu_firmware_flags)
