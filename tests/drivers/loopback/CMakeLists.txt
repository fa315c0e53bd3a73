betamu_add_cpputest(test_loopback_can SOURCES test_loopback_can.cpp
                    LIBS betamu_loopback_can betamu_hal_loopback)
