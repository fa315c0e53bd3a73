betamu_add_cpputest(test_config_loader SOURCES test_config_loader.cpp
  LIBS betamu_config betamu_build_params)
# The generator's own command line: a bad file exits with status 2 and writes nothing.
add_test(NAME config_gen_rejects_bad_file
  COMMAND sh -c "printf '[vehicle]\\nname = 1\\n' > bad.toml; rm -f out.hpp; \
$<TARGET_FILE:betamu-config-gen> bad.toml out.hpp 2> err.txt; rc=$?; cat err.txt; \
test $rc -eq 2 && grep -q 'bad.toml: vehicle.name: expected a string' err.txt && test ! -e out.hpp"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
