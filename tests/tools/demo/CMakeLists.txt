# tools/demo: a scenario that does not exist fails at once (before packages
# or the build) and points at --list; demo_report.py warns when the live run
# was disturbed (synthetic CSVs: 80 % agreement warns, 100 % does not; frames
# lost beyond the replay's count warn, the replay's own count does not) and
# writes its figures at 150 dpi with an SVG beside each.
add_test(NAME demo_unknown_scenario_fails_before_building
         COMMAND sh -c "out=$(${PROJECT_SOURCE_DIR}/tools/demo --scenario nosuch --out ${CMAKE_CURRENT_BINARY_DIR}/nosuch 2>&1); rc=$?; \
echo \"$out\"; [ $rc -eq 2 ] && echo \"$out\" | grep -q 'see --list' && [ ! -e ${CMAKE_CURRENT_BINARY_DIR}/nosuch ]")
add_test(NAME demo_report_warns_when_disturbed
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/demo_report_warning.py ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/report)
# matplotlib and fontconfig keep their caches and look for configuration in
# the build tree, not in ~/.cache, ~/.config and ~/.fonts (as tools/demo runs
# the report; docs/install.md).
set_tests_properties(demo_report_warns_when_disturbed PROPERTIES
  ENVIRONMENT_MODIFICATION "HOME=set:${PROJECT_BINARY_DIR}/matplotlib;XDG_CACHE_HOME=unset:;XDG_CONFIG_HOME=unset:;XDG_DATA_HOME=unset:;MPLCONFIGDIR=unset:;PYTHONNOUSERSITE=set:1")
