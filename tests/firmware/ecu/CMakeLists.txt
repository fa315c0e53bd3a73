# Host tests of the ECU images' target-independent parts (firmware/ecu is
# built by the ecu preset only; its pure sources are compiled in here).
betamu_add_cpputest(test_candump_line
  SOURCES test_candump_line.cpp ${PROJECT_SOURCE_DIR}/firmware/ecu/mps2/candump_line.cpp
  LIBS betamu_canlog betamu_candump betamu_hal)
target_include_directories(test_candump_line PRIVATE ${PROJECT_SOURCE_DIR}/firmware/ecu/mps2)
# The ECU images' check that they link nothing of the host-only vehicle-file
# loader (check_image.sh hostonly, tests ecu_no_host_config and
# ecu_stm32f4_no_host_config of the ecu preset) finds the loader's symbols in a
# host program that links it: the check can fail.
add_test(NAME ecu_hostonly_check_detects
  COMMAND sh ${PROJECT_SOURCE_DIR}/firmware/ecu/check_image.sh hostonly
          $<TARGET_FILE:betamu-config-gen> ${CMAKE_NM} ${CMAKE_OBJDUMP} canary)
set_tests_properties(ecu_hostonly_check_detects PROPERTIES
  PASS_REGULAR_EXPRESSION "ecu_hostonly_check_detects: OK, [0-9]+ loader/toml\\+\\+ symbols[^\n]*\n_ZN6betamu6config[0-9]+load_vehicle")
