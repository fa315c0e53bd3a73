betamu_add_cpputest(test_task_status SOURCES test_status.cpp LIBS betamu_task_status)
# test_control_task is registered once the receive checks (firmware/protocol/src/rx_check.cpp) land.
# betamu_add_cpputest(test_control_task SOURCES test_control_task.cpp LIBS betamu_task)
