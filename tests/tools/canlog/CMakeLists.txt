betamu_add_cpputest(test_candump_log SOURCES test_candump_log.cpp LIBS betamu_canlog)
betamu_add_cpputest(test_dbc SOURCES test_dbc.cpp LIBS betamu_canlog)
betamu_add_cpputest(test_log_reader SOURCES test_log_reader.cpp LIBS betamu_canlog ZLIB::ZLIB)
