# libFuzzer targets (docs/fuzzing.md), built only with BETAMU_FUZZ (preset
# host-fuzz: clang, -fsanitize=fuzzer,address,undefined). Each target links the
# same libraries as the unit tests of its component. As a ctest test each one
# runs its committed seed corpus (tests/fuzz/corpus/<target>/) and then
# -runs=N mutations with -seed=1, a deterministic regression run; new inputs
# go to build/host-fuzz/fuzz-work/<target>/, never into the committed corpus.
# tools/fuzz runs them for hours.
if(NOT BETAMU_FUZZ)
  return()
endif()

set(BETAMU_FUZZ_CORPUS_DIR ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus)

# betamu_add_fuzz(NAME RUNS n SOURCES a.cpp ... LIBS lib ...)
# RUNS: the -runs of the ctest test, chosen so that the test takes well under
# a minute on one core of the reference machine (docs/fuzzing.md has the
# measured times); -max_total_time=60 bounds it in any case.
function(betamu_add_fuzz name)
  cmake_parse_arguments(F "" "RUNS" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE betamu_host_flags betamu_default_vehicle ${F_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE BETAMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
  set(_work ${PROJECT_BINARY_DIR}/fuzz-work/${name})
  add_test(NAME ${name}
    COMMAND sh -c "rm -rf '${_work}' && mkdir -p '${_work}/new' '${_work}/artifacts' && \
exec \"$0\" -runs=${F_RUNS} -seed=1 -max_total_time=60 -timeout=30 -print_final_stats=1 \
-artifact_prefix='${_work}/artifacts/' '${_work}/new' '${BETAMU_FUZZ_CORPUS_DIR}/${name}'"
      $<TARGET_FILE:${name}>
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES LABELS fuzz TIMEOUT 90)
endfunction()

betamu_add_fuzz(fuzz_candump RUNS 50000 SOURCES fuzz_candump.cpp LIBS betamu_canlog)
betamu_add_fuzz(fuzz_asc RUNS 30000 SOURCES fuzz_asc.cpp LIBS betamu_canlog)
betamu_add_fuzz(fuzz_dbc RUNS 30000 SOURCES fuzz_dbc.cpp LIBS betamu_canlog)
betamu_add_fuzz(fuzz_config RUNS 100000 SOURCES fuzz_config.cpp LIBS betamu_config)
betamu_add_fuzz(fuzz_protocol RUNS 100000 SOURCES fuzz_protocol.cpp
  LIBS betamu_protocol betamu_canlog)
betamu_add_fuzz(fuzz_estimator RUNS 5000 SOURCES fuzz_estimator.cpp
  LIBS betamu_core betamu_config)
betamu_add_fuzz(fuzz_control_task RUNS 1500 SOURCES fuzz_control_task.cpp
  LIBS betamu_task betamu_config)
