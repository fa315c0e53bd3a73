betamu_add_cpputest(test_replay SOURCES test_replay.cpp LIBS betamu_replay betamu_canlog)
add_dependencies(test_replay betamu-replay)
