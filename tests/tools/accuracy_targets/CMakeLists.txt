# Accuracy targets (docs/results.md): simulator scenarios through the control task.
add_library(betamu_scenario_run STATIC scenario_run.cpp)
target_include_directories(betamu_scenario_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(betamu_scenario_run PUBLIC betamu_sim_can betamu_replay betamu_eval
                      betamu_config PRIVATE betamu_host_flags)
target_compile_definitions(betamu_scenario_run PRIVATE BETAMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A debugging aid: the estimator's internals against the truth.
add_executable(accuracy-trace trace_main.cpp)
target_link_libraries(accuracy-trace PRIVATE betamu_scenario_run CLI11::CLI11 betamu_version betamu_host_flags)
set_target_properties(accuracy-trace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

betamu_add_cpputest(test_core_accuracy_targets SOURCES test_accuracy_targets.cpp
                    LIBS betamu_scenario_run)
betamu_add_cpputest(test_core_accuracy_targets_slow SOURCES test_accuracy_targets_slow.cpp
                    LIBS betamu_scenario_run LABELS slow)

# A debugging aid: the outputs' dependence on the tick phase.
add_executable(accuracy-phase-sweep phase_sweep_main.cpp)
target_link_libraries(accuracy-phase-sweep PRIVATE betamu_scenario_run CLI11::CLI11 betamu_version betamu_host_flags)
set_target_properties(accuracy-phase-sweep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Data age: the alignment delay chosen from the measured sender phases (docs/performance.md).
betamu_add_cpputest(test_data_age SOURCES test_data_age.cpp LIBS betamu_scenario_run)
