betamu_add_cpputest(test_eval_metrics SOURCES test_eval_metrics.cpp LIBS betamu_eval)

# tools/eval end to end on one scenario (no plots): betamu-sim, betamu-replay and
# betamu-eval of this build; the lane change's rows for each variant asked for.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME eval_cli_lane_change COMMAND sh -c
    "BETAMU_BIN=$<TARGET_FILE_DIR:betamu-sim> ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/eval \
     --scenarios fig4_lane_change --variants nonlinear,linear,kinematic --jobs 1 \
     --out ${CMAKE_CURRENT_BINARY_DIR}/eval > ${CMAKE_CURRENT_BINARY_DIR}/eval.md && \
     grep -q '^| fig4_lane_change:nonlinear | ' ${CMAKE_CURRENT_BINARY_DIR}/eval.md && \
     grep -q '^| fig4_lane_change:linear | ' ${CMAKE_CURRENT_BINARY_DIR}/eval.md && \
     grep -q '^| fig4_lane_change:kinematic | ' ${CMAKE_CURRENT_BINARY_DIR}/eval.md && \
     grep -q '^fig4_lane_change,nonlinear,beta,' ${CMAKE_CURRENT_BINARY_DIR}/eval/metrics.csv")
endif()

# Issue 7's accuracy targets on the simulator's scenarios (sim -> control task -> metrics).
set(_accuracy_libs betamu_eval betamu_sim_can betamu_replay betamu_canlog betamu_params)
betamu_add_cpputest(test_accuracy_targets SOURCES test_accuracy_targets.cpp LIBS ${_accuracy_libs})
betamu_add_cpputest(test_accuracy_all_scenarios SOURCES test_accuracy_all_scenarios.cpp
                    LIBS ${_accuracy_libs} LABELS slow)
