betamu_add_cpputest(test_task_status SOURCES test_status.cpp LIBS betamu_task_status)
betamu_add_cpputest(test_control_task SOURCES test_control_task.cpp LIBS betamu_task)
betamu_add_cpputest(test_tick_loop SOURCES test_tick_loop.cpp
                    LIBS betamu_task betamu_hal_loopback betamu_loopback_can betamu_protocol)
