# Host library: candump log files (read, write, one line at a time) and a DBC
# reader. Used by the simulator, the replay tool and the tests.
# log_reader reads every accepted log format (candump, Vector ASC, gzip, stdin).
add_library(betamu_canlog STATIC src/candump_log.cpp src/dbc.cpp src/log_reader.cpp)
target_include_directories(betamu_canlog PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(betamu_canlog PUBLIC betamu_hal betamu_candump PRIVATE betamu_host_flags ZLIB::ZLIB)
