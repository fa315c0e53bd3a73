# The bxCAN driver on a register-level model of the peripheral (RM0090).
betamu_add_cpputest(test_bxcan
  SOURCES test_bxcan.cpp bxcan_model.cpp
  LIBS betamu_bxcan betamu_protocol)
target_include_directories(test_bxcan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The control task over the driver on the model (the production loop's parts).
betamu_add_cpputest(test_bxcan_task
  SOURCES test_bxcan_task.cpp bxcan_model.cpp
  LIBS betamu_bxcan betamu_task betamu_protocol betamu_params)
target_include_directories(test_bxcan_task PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
