betamu_add_cpputest(test_replay SOURCES test_replay.cpp LIBS betamu_replay betamu_canlog)
add_dependencies(test_replay betamu-replay)
# Every shipped scenario through the simulator and the replay, in-process.
betamu_add_cpputest(test_replay_scenarios SOURCES test_replay_scenarios.cpp
                    LIBS betamu_replay betamu_sim_can betamu_config)
