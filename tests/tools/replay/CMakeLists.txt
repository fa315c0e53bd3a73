betamu_add_cpputest(test_replay SOURCES test_replay.cpp LIBS betamu_replay betamu_canlog)
add_dependencies(test_replay betamu-replay)
# Every shipped scenario through the simulator and the replay, in-process
# (about 10 s of CPU in the Debug build): one executable, two ctest entries
# (its two test groups, half of the scenarios each) so that each stays short.
# (As betamu_add_cpputest does, but with two add_test.)
add_executable(test_replay_scenarios test_replay_scenarios.cpp
               ${PROJECT_SOURCE_DIR}/tests/support/cpputest_main.cpp)
target_link_libraries(test_replay_scenarios PRIVATE PkgConfig::CPPUTEST betamu_host_flags
                      betamu_replay betamu_sim_can betamu_config)
target_compile_definitions(test_replay_scenarios PRIVATE
  BETAMU_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BETAMU_BINARY_DIR="${PROJECT_BINARY_DIR}")
set_target_properties(test_replay_scenarios PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
foreach(_g a b)
  add_test(NAME test_replay_scenarios_${_g} COMMAND test_replay_scenarios -c -sg replay_scenarios_${_g})
  set_tests_properties(test_replay_scenarios_${_g} PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endforeach()
# Logs written by python-can, asc2log and log2asc, gzip and stdin replay as
# betamu's own format does (needs can-utils and python3-can: tools/debian-packages.txt).
add_test(NAME replay_foreign_logs COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/foreign_logs.sh ${PROJECT_BINARY_DIR}/bin)
# --summary-json on the fault scenarios states the rejections betamu-sim
# injected (its --injected file), by reason, exactly; the configuration hash
# agrees with an independent computation (summary_json.py).
add_test(NAME replay_summary_json_fault_scenarios
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/summary_json.py ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_SOURCE_DIR})
# betamu-batch --jobs 2 over 20 logs = 20 single replays = the documented GNU
# parallel command (replay_batch_dask: the Dask script, skipped where python3-dask is not installed,
# tools/debian-packages-full.txt):
# docs/batch.md; needs parallel (tools/debian-packages.txt).
foreach(_m parallel dask)
  add_test(NAME replay_batch_${_m} COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/batch.sh ${PROJECT_BINARY_DIR}/bin
                                          ${PROJECT_SOURCE_DIR} ${_m})
  # GNU parallel and Dask with a HOME in the build tree: their state and
  # configuration (~/.parallel, ~/.config/dask, ~/.config/fsspec) are not the
  # user's (docs/install.md, "What the README's commands touch").
  set_tests_properties(replay_batch_${_m} PROPERTIES SKIP_RETURN_CODE 77
    ENVIRONMENT_MODIFICATION "HOME=set:${CMAKE_CURRENT_BINARY_DIR}/home-${_m};XDG_CONFIG_HOME=set:${CMAKE_CURRENT_BINARY_DIR}/home-${_m}/.config;XDG_CACHE_HOME=set:${CMAKE_CURRENT_BINARY_DIR}/home-${_m}/.cache;PARALLEL_HOME=unset:;DASK_CONFIG=unset:")
endforeach()
# One hour of log time through betamu-replay: one BETA_MU per period, peak RSS
# of the hour at most 1.10x that of ten minutes (streaming replay).
betamu_add_cpputest(test_replay_long SOURCES test_replay_long.cpp LIBS betamu_canlog)
add_dependencies(test_replay_long betamu-replay betamu-sim)
set_tests_properties(test_replay_long PROPERTIES LABELS slow TIMEOUT 900)
