# betamu ECU image (Cortex-M4F, QEMU mps2-an386) and its on-target tests.
# Built only by the ecu preset (BETAMU_ECU=ON, cmake/toolchain-arm-none-eabi.cmake);
# docs/ecu.md describes the memory map, how to run it and the measured numbers.
if(NOT BETAMU_ECU)
  return()
endif()

set(BETAMU_HOST_TOOLS_DIR "${CMAKE_SOURCE_DIR}/build/host/bin" CACHE PATH
    "Directory of the host build's programs (betamu-config-gen)")
set(BETAMU_ECU_STEPS 2000 CACHE STRING "Estimator steps of the on-target self-test and benchmark")
set(BETAMU_ECU_FLASH_BUDGET 262144 CACHE STRING "Largest allowed text + data of the ECU image, bytes")
set(BETAMU_ECU_RAM_BUDGET 65536 CACHE STRING "Largest allowed data + bss + reserved stack, bytes")

# --- parameters compiled in at build time -----------------------------------
set(_gen ${BETAMU_HOST_TOOLS_DIR}/betamu-config-gen)
if(NOT EXISTS ${_gen})
  message(FATAL_ERROR
    "betamu-config-gen not found at ${_gen}.\n"
    "The ECU build compiles ${BETAMU_VEHICLE_FILE} into constant data with the host build's "
    "generator: build the host preset first (cmake --preset host && cmake --build --preset host; "
    "tools/check does this), or set BETAMU_HOST_TOOLS_DIR to the directory that holds it.")
endif()
if(NOT EXISTS ${BETAMU_VEHICLE_FILE})
  message(FATAL_ERROR "BETAMU_VEHICLE_FILE ${BETAMU_VEHICLE_FILE} does not exist")
endif()
set(_params_dir ${CMAKE_BINARY_DIR}/generated)
set(_params_hpp ${_params_dir}/betamu/build_params.hpp)
add_custom_command(
  OUTPUT ${_params_hpp}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_params_dir}/betamu
  COMMAND ${_gen} ${BETAMU_VEHICLE_FILE} ${_params_hpp}
  DEPENDS ${_gen} ${BETAMU_VEHICLE_FILE}
  COMMENT "betamu-config-gen: ${BETAMU_VEHICLE_FILE} -> build_params.hpp"
  VERBATIM)
add_custom_target(betamu_build_params_hpp DEPENDS ${_params_hpp})

file(REAL_PATH ${BETAMU_VEHICLE_FILE} _vehicle)
file(REAL_PATH ${PROJECT_SOURCE_DIR}/config/vehicles/compact-4wm-ev.toml _default_vehicle)
if(_vehicle STREQUAL _default_vehicle)
  set(_is_default_vehicle 1)
else()
  set(_is_default_vehicle 0)
endif()

# --- the image ----------------------------------------------------------------
set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/mps2/mps2_an386.ld)
# The QEMU images (mps2/: start-up, semihosting, the self-test runner).
set(_mps2 ${CMAKE_CURRENT_SOURCE_DIR}/mps2)
add_executable(betamu-ecu
  mps2/startup.cpp mps2/semihosting.cpp mps2/cycle_counter.cpp mps2/ecu_test.cpp
  mps2/synthetic_drive.cpp mps2/selftest_main.cpp mps2/driver_tests.cpp mps2/candump_line.cpp
  ${_params_hpp})
set_target_properties(betamu-ecu PROPERTIES SUFFIX .elf LINK_DEPENDS ${_ld})
add_dependencies(betamu-ecu betamu_build_params_hpp)
target_include_directories(betamu-ecu PRIVATE ${_params_dir} ${_mps2})
target_compile_definitions(betamu-ecu PRIVATE
  BETAMU_ECU_STEPS=${BETAMU_ECU_STEPS}
  BETAMU_ECU_DEFAULT_VEHICLE=${_is_default_vehicle})
target_link_libraries(betamu-ecu PRIVATE betamu_firmware_flags betamu_candump betamu_core betamu_params
  betamu_protocol betamu_task betamu_bxcan betamu_hal_cortexm)
# Short __FILE__ strings in the image (check messages), independent of the checkout path.
target_compile_options(betamu-ecu PRIVATE -fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)
target_link_options(betamu-ecu PRIVATE -T${_ld} -Wl,-Map=$<TARGET_FILE:betamu-ecu>.map
  -Wl,--print-memory-usage --specs=rdimon.specs)

# A deliberately double-precision program linked the same way: proves that the
# double-helper check can fail (test ecu_no_double_helpers_detects).
add_executable(betamu-ecu-double-canary mps2/startup.cpp mps2/semihosting.cpp mps2/double_canary.cpp)
set_target_properties(betamu-ecu-double-canary PROPERTIES SUFFIX .elf LINK_DEPENDS ${_ld})
target_include_directories(betamu-ecu-double-canary PRIVATE ${_mps2})
target_link_libraries(betamu-ecu-double-canary PRIVATE betamu_hal_cortexm)  # start-up headers
target_link_options(betamu-ecu-double-canary PRIVATE -T${_ld} --specs=rdimon.specs)

# --- the PRODUCTION image: STM32F407, 168 MHz, bxCAN ---------------------------
# Not runnable here (no STM32 emulation with RCC and bxCAN): verified by link,
# size and symbol checks (ecu_stm32f4_*) and by tools/report-ecu.
set(_ld_f4 ${CMAKE_CURRENT_SOURCE_DIR}/stm32f4/stm32f407.ld)
add_executable(betamu-ecu-stm32f4 stm32f4/startup.cpp stm32f4/main.cpp ${_params_hpp})
set_target_properties(betamu-ecu-stm32f4 PROPERTIES SUFFIX .elf LINK_DEPENDS ${_ld_f4})
add_dependencies(betamu-ecu-stm32f4 betamu_build_params_hpp)
target_include_directories(betamu-ecu-stm32f4 PRIVATE ${_params_dir} ${CMAKE_CURRENT_SOURCE_DIR}/stm32f4)
target_link_libraries(betamu-ecu-stm32f4 PRIVATE betamu_firmware_flags betamu_core betamu_params
  betamu_protocol betamu_task betamu_bxcan betamu_hal_cortexm betamu_hal_stm32f4)
target_compile_options(betamu-ecu-stm32f4 PRIVATE -fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)
target_link_options(betamu-ecu-stm32f4 PRIVATE -T${_ld_f4}
  -Wl,-Map=$<TARGET_FILE:betamu-ecu-stm32f4>.map -Wl,--print-memory-usage)

# --- on-target tests (ctest --preset ecu) -------------------------------------
find_program(BETAMU_QEMU_ARM qemu-system-arm)
if(NOT BETAMU_QEMU_ARM)
  message(FATAL_ERROR "qemu-system-arm not found: apt-get install qemu-system-arm "
                      "(tools/debian-packages-full.txt)")
endif()
find_program(BETAMU_ARM_SIZE arm-none-eabi-size)
if(NOT BETAMU_ARM_SIZE OR NOT CMAKE_NM OR NOT CMAKE_OBJDUMP)
  message(FATAL_ERROR "arm-none-eabi-size/nm/objdump not found: apt-get install binutils-arm-none-eabi")
endif()
# The top-level CMakeLists.txt enables testing for the host build only; ctest
# reads the build root's CTestTestfile.cmake, so point it at this directory.
if(NOT CMAKE_TESTING_ENABLED)
  file(WRITE ${CMAKE_BINARY_DIR}/CTestTestfile.cmake
       "# Written by firmware/ecu/CMakeLists.txt: the ECU build's tests.\nsubdirs(\"firmware/ecu\")\n")
endif()
enable_testing()

add_test(NAME ecu_selftest_qemu
  COMMAND ${BETAMU_QEMU_ARM} -machine mps2-an386 -cpu cortex-m4 -nographic -monitor none
          -semihosting -icount shift=0 -kernel $<TARGET_FILE:betamu-ecu>)
set_tests_properties(ecu_selftest_qemu PROPERTIES
  TIMEOUT 120 LABELS "ecu;slow"
  FAIL_REGULAR_EXPRESSION "FAULT|Errors \\(|check failed")

set(_check ${CMAKE_CURRENT_SOURCE_DIR}/check_image.sh)
add_test(NAME ecu_no_double_helpers
  COMMAND sh ${_check} doubles $<TARGET_FILE:betamu-ecu> ${CMAKE_NM} ${CMAKE_OBJDUMP})
add_test(NAME ecu_no_heap_no_stdio
  COMMAND sh ${_check} runtime $<TARGET_FILE:betamu-ecu> ${CMAKE_NM} ${CMAKE_OBJDUMP})
add_test(NAME ecu_no_host_config
  COMMAND sh ${_check} hostonly $<TARGET_FILE:betamu-ecu> ${CMAKE_NM} ${CMAKE_OBJDUMP})
add_test(NAME ecu_image_size
  COMMAND sh ${_check} size $<TARGET_FILE:betamu-ecu> ${BETAMU_ARM_SIZE}
          ${BETAMU_ECU_FLASH_BUDGET} ${BETAMU_ECU_RAM_BUDGET} ${CMAKE_NM})
add_test(NAME ecu_no_double_helpers_detects
  COMMAND sh ${_check} doubles $<TARGET_FILE:betamu-ecu-double-canary> ${CMAKE_NM} ${CMAKE_OBJDUMP}
          canary)
set_tests_properties(ecu_no_double_helpers_detects PROPERTIES
  PASS_REGULAR_EXPRESSION "__aeabi_dmul  called from:[^\n]*betamu_canary_double_math")
set_tests_properties(ecu_no_double_helpers ecu_no_heap_no_stdio ecu_no_host_config ecu_image_size
  ecu_no_double_helpers_detects PROPERTIES LABELS ecu)

# --- checks of the PRODUCTION image (the one that is flashed) ------------------
set(BETAMU_ECU_STM32F4_FLASH_BUDGET 262144 CACHE STRING "Largest allowed text + data of the STM32F4 image, bytes")
set(BETAMU_ECU_STM32F4_RAM_BUDGET 65536 CACHE STRING "Largest allowed data + bss + stack of the STM32F4 image, bytes")
add_test(NAME ecu_stm32f4_no_double_helpers
  COMMAND sh ${_check} doubles $<TARGET_FILE:betamu-ecu-stm32f4> ${CMAKE_NM} ${CMAKE_OBJDUMP})
add_test(NAME ecu_stm32f4_no_heap_no_stdio
  COMMAND sh ${_check} runtime $<TARGET_FILE:betamu-ecu-stm32f4> ${CMAKE_NM} ${CMAKE_OBJDUMP})
add_test(NAME ecu_stm32f4_no_host_config
  COMMAND sh ${_check} hostonly $<TARGET_FILE:betamu-ecu-stm32f4> ${CMAKE_NM} ${CMAKE_OBJDUMP})
add_test(NAME ecu_stm32f4_image_size
  COMMAND sh ${_check} size $<TARGET_FILE:betamu-ecu-stm32f4> ${BETAMU_ARM_SIZE}
          ${BETAMU_ECU_STM32F4_FLASH_BUDGET} ${BETAMU_ECU_STM32F4_RAM_BUDGET} ${CMAKE_NM})
add_test(NAME ecu_stm32f4_vectors
  COMMAND sh ${_check} vectors $<TARGET_FILE:betamu-ecu-stm32f4> ${CMAKE_NM} ${CMAKE_OBJDUMP})
set_tests_properties(ecu_stm32f4_no_double_helpers ecu_stm32f4_no_heap_no_stdio ecu_stm32f4_no_host_config
  ecu_stm32f4_image_size ecu_stm32f4_vectors PROPERTIES LABELS ecu)

# --- on-target replay (QEMU mps2-an386, SysTick-driven control task) ------------
set(BETAMU_ECU_REPLAY_SCENARIOS "fig4_lane_change:4;sine_dwell_80kmh:8" CACHE STRING
    "Scenarios (config/scenarios) and seconds of log of the on-target replay tests")
add_executable(betamu-ecu-replay
  mps2/startup.cpp mps2/semihosting.cpp mps2/cycle_counter.cpp mps2/candump_line.cpp
  mps2/candump_reader.cpp mps2/replay_main.cpp ${_params_hpp})
set_target_properties(betamu-ecu-replay PROPERTIES SUFFIX .elf LINK_DEPENDS ${_ld})
add_dependencies(betamu-ecu-replay betamu_build_params_hpp)
target_include_directories(betamu-ecu-replay PRIVATE ${_params_dir} ${_mps2})
target_link_libraries(betamu-ecu-replay PRIVATE betamu_firmware_flags betamu_candump betamu_core betamu_params
  betamu_protocol betamu_task betamu_hal_cortexm)
target_compile_options(betamu-ecu-replay PRIVATE -fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)
target_link_options(betamu-ecu-replay PRIVATE -T${_ld} --specs=rdimon.specs)

# Each scenario: a linear-region manoeuvre and one that saturates the tyres
# (the arctan model and mu identification on the target's libm).
foreach(_item IN LISTS BETAMU_ECU_REPLAY_SCENARIOS)
  string(REPLACE ":" ";" _pair ${_item})
  list(GET _pair 0 _scenario)
  list(GET _pair 1 _seconds)
  add_test(NAME ecu_replay_qemu_${_scenario}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/mps2/replay_test.sh ${BETAMU_HOST_TOOLS_DIR}
            ${BETAMU_QEMU_ARM} $<TARGET_FILE:betamu-ecu-replay> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/replay-${_scenario} ${_scenario} ${_seconds})
  set_tests_properties(ecu_replay_qemu_${_scenario} PROPERTIES TIMEOUT 300 LABELS "ecu;slow"
    FAIL_REGULAR_EXPRESSION "FAULT|REPLAY FAILED|compare_replay: FAILED")
endforeach()
# The per-function profile (tools/ecu-profile, docs/ecu.md): its control step,
# rebuilt from QEMU's block trace and call stack, must equal the image's own
# SysTick measurement within 1 % (mean and max), or the profile is wrong.
add_test(NAME ecu_profile_matches_cost
  COMMAND python3 ${PROJECT_SOURCE_DIR}/tools/ecu-profile --elf $<TARGET_FILE:betamu-ecu-replay>
          --host-bin ${BETAMU_HOST_TOOLS_DIR} --qemu ${BETAMU_QEMU_ARM} --work ${CMAKE_CURRENT_BINARY_DIR}/profile --top 10
          --check-cost 1)
set_tests_properties(ecu_profile_matches_cost PROPERTIES TIMEOUT 300 LABELS "ecu;slow")
# Worst-case stack of the production image from its code (frames checked
# against -fstack-usage); fails on recursion or dynamic frames, or when the
# worst case exceeds half of the reserved stack.
add_test(NAME ecu_stm32f4_stack
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/stack_usage.py ${CMAKE_OBJDUMP} ${CMAKE_NM}
          $<TARGET_FILE:betamu-ecu-stm32f4> --su-dir ${CMAKE_BINARY_DIR} --max-bytes 8192)
set_tests_properties(ecu_stm32f4_stack PROPERTIES LABELS ecu
  FAIL_REGULAR_EXPRESSION "UNBOUNDED|[1-9][0-9]* differ")
# The production image boots on QEMU's STM32F405 model (netduinoplus2: no RCC,
# no bxCAN) to main and through the clock tree's failure path.
add_test(NAME ecu_stm32f4_boot_qemu
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/stm32f4/boot_test.py ${BETAMU_QEMU_ARM} ${CMAKE_NM}
          $<TARGET_FILE:betamu-ecu-stm32f4>)
set_tests_properties(ecu_stm32f4_boot_qemu PROPERTIES LABELS ecu TIMEOUT 120
  PASS_REGULAR_EXPRESSION "boot_test: OK")
