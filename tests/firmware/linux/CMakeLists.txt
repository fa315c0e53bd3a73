betamu_add_cpputest(test_linux_loop SOURCES test_linux_loop.cpp
                    LIBS betamu_linux_loop betamu_hal_loopback betamu_protocol)
