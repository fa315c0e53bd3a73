# Cortex-M core peripherals shared by the ECU backends (hal/stm32f4 and the
# QEMU mps2-an386 images): the SysTick timebase (monotonic clock + periodic
# tick). Built on the host too, for its tests (registers injectable). Its
# header-only register access (mmio.hpp) and reset-handler steps (reset.hpp)
# are used by the ECU builds alone.
add_library(betamu_hal_cortexm STATIC src/systick_timebase.cpp)
target_include_directories(betamu_hal_cortexm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_hal_cortexm PUBLIC betamu_hal PRIVATE betamu_firmware_flags)
