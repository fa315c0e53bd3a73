# The change indicator (docs/change-indication.md): betamu-change-indication
# writes the control task's per-tick outputs of a few scenarios; the committed
# files in tests/change_indication are compared byte for byte.
# tools/change-indication regenerates them (--update).
add_executable(betamu-change-indication generate.cpp)
target_link_libraries(betamu-change-indication PRIVATE betamu_replay betamu_sim_can betamu_config CLI11::CLI11 betamu_version
                      betamu_host_flags)

# Only in the host preset (Debug, no sanitizer): the committed files are that
# build's floats; the other presets compile with other flags (-O2, sanitizers)
# and need not print the same %.6g digits.
if(BETAMU_TESTS AND CMAKE_BUILD_TYPE STREQUAL "Debug" AND NOT BETAMU_SANITIZE)
  add_test(NAME change_indication
           COMMAND betamu-change-indication --out ${PROJECT_BINARY_DIR}/change-indication
                   --expected ${PROJECT_SOURCE_DIR}/tests/change_indication)
endif()
