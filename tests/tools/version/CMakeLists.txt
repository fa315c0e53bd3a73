# Every host program's --version prints the project version and the git
# revision and exits 0; outside a git checkout the revision is "unknown".
add_test(NAME version_every_program
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_version.sh ${PROJECT_VERSION}
                 $<TARGET_FILE:betamu-replay> $<TARGET_FILE:betamu-linux> $<TARGET_FILE:betamu-sim>
                 $<TARGET_FILE:betamu-decode> $<TARGET_FILE:betamu-eval> $<TARGET_FILE:betamu-batch>
                 $<TARGET_FILE:betamu-config-gen> $<TARGET_FILE:betamu-change-indication>)
add_test(NAME version_unknown_outside_git
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_unknown.sh ${CMAKE_COMMAND}
                 ${PROJECT_SOURCE_DIR}/cmake/version.cmake)
