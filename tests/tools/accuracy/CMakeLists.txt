betamu_add_cpputest(test_eval_metrics SOURCES test_eval_metrics.cpp LIBS betamu_eval)

# tools/eval end to end on one scenario (no plots): betamu-sim, betamu-replay and
# betamu-eval of this build; the lane change's rows for each variant asked for,
# and the progress line on stderr as the scenario finishes ("[1/1] scenario ... done").
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME eval_cli_lane_change COMMAND sh -c
    "BETAMU_BIN=$<TARGET_FILE_DIR:betamu-sim> ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/eval \
     --scenarios fig4_lane_change --variants nonlinear,linear,kinematic --jobs 1 \
     --out ${CMAKE_CURRENT_BINARY_DIR}/eval > ${CMAKE_CURRENT_BINARY_DIR}/eval.md \
     2> ${CMAKE_CURRENT_BINARY_DIR}/eval.err && \
     grep -Eq '^tools/eval: \\[1/1\\] scenario fig4_lane_change done \\([0-9.]+ s' ${CMAKE_CURRENT_BINARY_DIR}/eval.err && \
     grep -q '^| fig4_lane_change:nonlinear | ' ${CMAKE_CURRENT_BINARY_DIR}/eval.md && \
     grep -q '^| fig4_lane_change:linear | ' ${CMAKE_CURRENT_BINARY_DIR}/eval.md && \
     grep -q '^| fig4_lane_change:kinematic | ' ${CMAKE_CURRENT_BINARY_DIR}/eval.md && \
     grep -q '^fig4_lane_change,nonlinear,beta,' ${CMAKE_CURRENT_BINARY_DIR}/eval/metrics.csv")
  # A scenario that does not exist fails at once (exit 2, before anything is
  # built or written: BETAMU_BIN points nowhere) and points at --list, which
  # names the shipped scenarios.
  add_test(NAME eval_unknown_scenario_fails_before_building COMMAND sh -c
    "rm -rf ${CMAKE_CURRENT_BINARY_DIR}/nosuch; \
     out=$(BETAMU_BIN=/nonexistent ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/eval \
       --scenarios fig4_lane_change,nosuch --out ${CMAKE_CURRENT_BINARY_DIR}/nosuch 2>&1); rc=$?; echo \"$out\"; \
     [ $rc -eq 2 ] && echo \"$out\" | grep -q \"no scenario 'nosuch' (config/scenarios/nosuch.toml does not exist); see --list\" && \
     [ ! -e ${CMAKE_CURRENT_BINARY_DIR}/nosuch ] && \
     ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/eval --list | grep -qx fig4_lane_change")
endif()

# The accuracy targets (docs/results.md) are in tests/tools/accuracy_targets.
