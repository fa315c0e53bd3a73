# Every host program's --version prints the project version and the git
# revision and exits 0; outside a git checkout the revision is "unknown".
# Every program answers --help (exit 0) and refuses an unknown option (exit 2)
# instead of running (one CLI11 parse, betamu::version::parse_command_line).
set(_programs
    $<TARGET_FILE:betamu-replay> $<TARGET_FILE:betamu-linux> $<TARGET_FILE:betamu-sim>
    $<TARGET_FILE:betamu-decode> $<TARGET_FILE:betamu-eval> $<TARGET_FILE:betamu-batch>
    $<TARGET_FILE:betamu-config-gen> $<TARGET_FILE:betamu-change-indication>
    $<TARGET_FILE:betamu-bench> $<TARGET_FILE:core-step-bench> $<TARGET_FILE:accuracy-trace>
    $<TARGET_FILE:accuracy-phase-sweep> $<TARGET_FILE:dbc-dump>)
add_test(NAME version_every_program
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_version.sh ${PROJECT_VERSION} ${_programs})
add_test(NAME cli_every_program COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.sh ${_programs})
add_test(NAME version_unknown_outside_git
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_unknown.sh ${CMAKE_COMMAND}
                 ${PROJECT_SOURCE_DIR}/cmake/version.cmake)
