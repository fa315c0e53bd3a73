# The generator's own command line: a bad file exits with status 2 and writes nothing.
# (Each test its own output files: ctest -j runs them at the same time in this directory.)
add_test(NAME config_gen_rejects_bad_file
  COMMAND sh -c "printf '[vehicle]\\nname = 1\\n' > bad.toml; rm -f out-bad.hpp; \
$<TARGET_FILE:betamu-config-gen> bad.toml out-bad.hpp 2> err-bad.txt; rc=$?; cat err-bad.txt; \
test $rc -eq 2 && grep -q 'bad.toml: vehicle.name: expected a string' err-bad.txt && test ! -e out-bad.hpp"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# docs/configuration.md's key table is the schema's (regenerate with
# betamu-config-gen --markdown when a key changes).
add_test(NAME config_doc_matches_schema
  COMMAND sh -c "sed -n '/<!-- keys:begin -->/,/<!-- keys:end -->/p' docs/configuration.md | sed '1d;$d' > ${CMAKE_CURRENT_BINARY_DIR}/doc_keys.md && \
$<TARGET_FILE:betamu-config-gen> --markdown | diff -u ${CMAKE_CURRENT_BINARY_DIR}/doc_keys.md - && echo same"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
# Debian's toml++ 3.3.0 has internal faults on these two inputs (docs/fuzzing.md);
# the loader refuses them before toml++ parses them: exit status 2 and a message.
add_test(NAME config_gen_rejects_toml_fault_inputs
  COMMAND sh -c "for f in toml-fault-nul toml-fault-u038a; do rm -f out-fault.hpp; \
$<TARGET_FILE:betamu-config-gen> ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/fuzz_config/$f.toml out-fault.hpp 2> err-fault.txt; rc=$?; \
cat err-fault.txt; test $rc -eq 2 && grep -q \"$f.toml:1: \" err-fault.txt && test ! -e out-fault.hpp || exit 1; done"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
