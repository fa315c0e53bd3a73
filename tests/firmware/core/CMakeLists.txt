# Tests of the estimation core (firmware/core).
betamu_add_cpputest(test_core_tire SOURCES test_tire.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_observer SOURCES test_observer.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_speed SOURCES test_speed.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_mu SOURCES test_mu.cpp LIBS betamu_core)
betamu_add_cpputest(test_core_offsets SOURCES test_offsets.cpp LIBS betamu_core)
