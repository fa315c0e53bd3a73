betamu_add_cpputest(test_hal_loopback SOURCES test_manual_tick.cpp
                    LIBS betamu_hal_loopback)
