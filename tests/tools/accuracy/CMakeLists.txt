betamu_add_cpputest(test_eval_metrics SOURCES test_eval_metrics.cpp LIBS betamu_eval)

# tools/eval end to end on the lane change's two scenarios: betamu-sim,
# betamu-replay and betamu-eval of this build; the lane change's rows for each
# variant asked for, the progress line on stderr as each scenario finishes
# ("[1/2] scenario ... done"), and its figure (Fig. 4) as a 150 dpi PNG (the
# pHYs chunk) with an SVG beside it.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(_fig ${CMAKE_CURRENT_BINARY_DIR}/plots/fig4_lane_change)
  add_test(NAME eval_cli_lane_change COMMAND sh -c
    "rm -rf ${CMAKE_CURRENT_BINARY_DIR}/plots; \
     BETAMU_BIN=$<TARGET_FILE_DIR:betamu-sim> ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/eval \
     --scenarios fig4_lane_change,fig4_lane_change_mf --variants nonlinear,linear,kinematic --jobs 1 \
     --plots ${CMAKE_CURRENT_BINARY_DIR}/plots \
     --out ${CMAKE_CURRENT_BINARY_DIR}/eval > ${CMAKE_CURRENT_BINARY_DIR}/eval.md \
     2> ${CMAKE_CURRENT_BINARY_DIR}/eval.err && \
     grep -Eq '^tools/eval: \\[1/2\\] scenario fig4_lane_change done \\([0-9.]+ s' ${CMAKE_CURRENT_BINARY_DIR}/eval.err && \
     grep -Eq '^tools/eval: \\[2/2\\] scenario fig4_lane_change_mf done \\([0-9.]+ s' ${CMAKE_CURRENT_BINARY_DIR}/eval.err && \
     ${Python3_EXECUTABLE} -c \"import struct,sys; d=open(sys.argv[1],'rb').read(); i=d.find(b'pHYs'); \
sys.exit(0 if i > 0 and round(struct.unpack('>I', d[i+4:i+8])[0] * 0.0254) == 150 else 1)\" ${_fig}.png && \
     grep -q '<svg' ${_fig}.svg && \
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
