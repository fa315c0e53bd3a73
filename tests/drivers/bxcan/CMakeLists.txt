# The bxCAN driver on a register-level model of the peripheral (RM0090).
betamu_add_cpputest(test_bxcan
  SOURCES test_bxcan.cpp bxcan_model.cpp
  LIBS betamu_bxcan betamu_protocol)
target_include_directories(test_bxcan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
