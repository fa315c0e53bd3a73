# Every key of the schema has an effect (docs/configuration.md, "Every key
# has an effect"): simulated drives replayed in-process with one key changed.
betamu_add_cpputest(test_param_effects SOURCES test_param_effects.cpp
                    LIBS betamu_replay betamu_sim_can betamu_config)
set_tests_properties(test_param_effects PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# About 16 s of CPU in the Debug build (some 120 replays of 10-24 s drives).
set_tests_properties(test_param_effects PROPERTIES TIMEOUT 600)
