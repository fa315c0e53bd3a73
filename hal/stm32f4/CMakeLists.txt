# STM32F4 (STM32F407, 168 MHz) backend of the ECU: clock tree (RCC, PLL from
# HSE, flash wait states), independent watchdog, CAN1 pins and interrupts.
# The CAN controller itself is drivers/bxcan; the clock and tick are the
# Cortex-M SysTick timebase (hal/cortexm). ECU build only.
if(NOT BETAMU_ECU)
  return()
endif()
add_library(betamu_hal_stm32f4 STATIC src/rcc.cpp src/iwdg.cpp src/board.cpp)
target_include_directories(betamu_hal_stm32f4 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_hal_stm32f4 PUBLIC betamu_hal betamu_hal_cortexm
  PRIVATE betamu_firmware_flags)
