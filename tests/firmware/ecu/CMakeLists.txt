# Host tests of the ECU images' target-independent parts (firmware/ecu is
# built by the ecu preset only; its pure sources are compiled in here).
betamu_add_cpputest(test_candump_line
  SOURCES test_candump_line.cpp ${PROJECT_SOURCE_DIR}/firmware/ecu/mps2/candump_line.cpp
  LIBS betamu_canlog betamu_candump betamu_hal)
target_include_directories(test_candump_line PRIVATE ${PROJECT_SOURCE_DIR}/firmware/ecu/mps2)
